"""The Python API mirrors the CLI: `flexrocket.load_case` → `Case` with one method a job, the
same functions the CLI calls (the CLI's JSON is the results' own `as_dict`)."""

from __future__ import annotations

import ast
import importlib
import json
from pathlib import Path

import numpy as np
import pytest

import flexrocket
from flexrocket.cli import main
from flexrocket.stability.sweep import SweepSpec, run_sweep


@pytest.fixture(scope="module")
def case():
    return flexrocket.load_case("examples/sounding_rocket.toml")


def test_case_has_every_job(case):
    for job in ("model", "modes", "body", "aero", "fly", "drop", "stability", "sweep",
                "plant", "plants", "flutter", "flutter_margins", "flutter_thickness"):
        assert callable(getattr(case, job)), job


def test_sweep_api_is_the_cli_sweep(case, capsys):
    res = case.sweep("1mm:2mm:2", [1.2, 2.0], models="detailed")
    ref = run_sweep(case, SweepSpec(thickness=np.array([1e-3, 2e-3]), mach=np.array([1.2, 2.0]),
                                    models=("detailed",)))
    np.testing.assert_allclose(res.sigma["detailed"], ref.sigma["detailed"], rtol=1e-12)
    assert main(["sweep", "examples/sounding_rocket.toml", "--thickness", "1mm:2mm:2",
                 "--mach", "1.2,2.0", "--model", "detailed", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    np.testing.assert_allclose(out["sigma_d"]["detailed"], res.sigma["detailed"], rtol=1e-9)


def test_stability_api_is_the_cli_stability(case, capsys):
    st = case.stability(mach=1.5).as_dict()
    assert main(["stability", "examples/sounding_rocket.toml", "--mach", "1.5", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["sigma_d"] == pytest.approx(st["sigma_d"], rel=1e-9)


# ---------------------------------------------------------------------- the public surface
SRC = Path(__file__).resolve().parents[1] / "src" / "flexrocket"
#: modules whose names the package does not offer: the compiled kernels and their warm-up
INTERNAL = {"aero": {"kernels"}, "dynamics": {"kernel", "etd_kernel", "segment_kernel", "warmup"},
            "flexbody": {"compiled"},
            "fem": {"slepc_worker"}}  # the last: a script run under MPI (fem.slepc)


def _module_names():
    for path in sorted(SRC.rglob("*.py")):
        parts = path.relative_to(SRC.parent).with_suffix("").parts
        yield ".".join(parts[:-1] if parts[-1] == "__init__" else parts), path


def _defined(tree) -> set[str]:
    """The names a module's top level binds itself (not by import), in ``if``/``try``
    blocks too, not inside functions or classes."""
    out: set[str] = set()

    def visit(stmts):
        for node in stmts:
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                out.add(node.name)
            elif isinstance(node, (ast.Assign, ast.AnnAssign, ast.AugAssign)):
                targets = node.targets if isinstance(node, ast.Assign) else [node.target]
                out.update(n.id for t in targets for n in ast.walk(t) if isinstance(n, ast.Name))
            elif isinstance(node, (ast.If, ast.Try, ast.With, ast.For)):
                for field in ("body", "orelse", "finalbody"):
                    visit(getattr(node, field, []))
                for handler in getattr(node, "handlers", []):
                    visit(handler.body)

    visit(tree.body)
    return out


def test_every_module_says_what_it_offers():
    # each module has an __all__ of names it defines (one home for each name: no re-export)
    missing, foreign = [], []
    for name, path in _module_names():
        if path.name == "__init__.py":
            continue
        module = importlib.import_module(name)
        names = getattr(module, "__all__", None)
        if names is None:
            missing.append(name)
            continue
        defined = _defined(ast.parse(path.read_text(encoding="utf-8")))
        foreign += [f"{name}.{n}" for n in names if n not in defined and n != "sniff"]
        assert all(hasattr(module, n) for n in names), name
    assert not missing, missing
    assert not foreign, foreign


def test_each_package_offers_its_modules_public_names():
    # the lazy tables of the subpackages' __init__ (`flexrocket.lazy`) against the modules'
    # own __all__: every public name of every module (but the kernels) and nothing else
    for pkg_dir in sorted(p for p in SRC.iterdir() if (p / "__init__.py").exists()):
        pkg = importlib.import_module(f"flexrocket.{pkg_dir.name}")
        want = set()
        for path in pkg_dir.glob("*.py"):
            if path.name == "__init__.py" or path.stem in INTERNAL.get(pkg_dir.name, ()):
                continue
            module = importlib.import_module(f"flexrocket.{pkg_dir.name}.{path.stem}")
            defined = _defined(ast.parse(path.read_text(encoding="utf-8")))
            want |= {n for n in module.__all__ if n in defined}
        if pkg_dir.name == "fem":
            want |= {"read_model", "write_model"}  # the format registry's entry points
        assert set(pkg.__all__) == want, pkg_dir.name
        for n in pkg.__all__:
            assert getattr(pkg, n) is not None


def test_the_package_offers_the_entry_points():
    from flexrocket.case import Case, load_case

    assert flexrocket.load_case is load_case and flexrocket.Case is Case
    assert {"read_model", "reduce_model", "estimate", "load_vehicle", "FEModel",
            "FlexibleBody", "ConfigError"} <= set(flexrocket.__all__)
    assert flexrocket.aero.estimator.estimate is flexrocket.estimate  # submodules as attributes
    for name in flexrocket.__all__:
        assert getattr(flexrocket, name) is not None, name
    with pytest.raises(AttributeError):
        flexrocket.no_such_name  # noqa: B018


def test_no_private_name_crosses_a_module_boundary():
    # `from .x import _y` between flexrocket's modules: a private name is its module's own
    found = []
    for name, path in _module_names():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and (node.level > 0 or (
                    node.module or "").startswith("flexrocket")):
                found += [f"{name}: {a.name}" for a in node.names
                          if a.name.startswith("_") and not a.name.startswith("__")]
    assert not found, found


def test_library_errors_name_parameters_and_the_cli_its_options(capsys):
    # the library says which parameter is wrong; the CLI says it with the option that set it
    from flexrocket.errors import ParameterError
    from flexrocket.montecarlo import parse_until

    with pytest.raises(ParameterError) as info:
        parse_until("apogee:ci=-1%")
    assert info.value.parameter == "until" and "--" not in str(info.value)
    assert main(["montecarlo", "examples/sounding_rocket.toml", "-n", "2",
                 "--until", "apogee:sigma=1"]) == 2
    assert "--until: expected OUTPUT:ci=X%" in capsys.readouterr().err


def _docstring_lines(tree) -> set[int]:
    """The line numbers of a module's docstrings (module, classes, functions)."""
    lines: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)) \
                and node.body and isinstance(node.body[0], ast.Expr) \
                and isinstance(node.body[0].value, ast.Constant) \
                and isinstance(node.body[0].value.value, str):
            lines.update(range(node.body[0].lineno, node.body[0].end_lineno + 1))
    return lines


def test_a_long_function_says_why_it_reads_best_whole():
    # a function over 120 lines of code only where one sequence reads best whole, with a line
    # saying so; its docstring (numpydoc Parameters/Returns) is documentation, not length
    long = []
    for name, path in _module_names():
        text = path.read_text(encoding="utf-8")
        tree = ast.parse(text)
        doc = _docstring_lines(tree)
        for node in ast.walk(tree):
            if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            span = range(node.lineno, node.end_lineno + 1)
            if sum(k not in doc for k in span) > 120:
                body = "\n".join(text.split("\n")[node.lineno - 1:node.end_lineno])
                if "# Read whole (over 120 lines):" not in body:
                    long.append(f"{name}.{node.name}")
    assert not long, long


def test_no_module_is_over_a_thousand_lines():
    # of code: the docstrings are not counted (as for the functions above)
    big = {}
    for name, path in _module_names():
        text = path.read_text(encoding="utf-8")
        n = len(text.splitlines()) - len(_docstring_lines(ast.parse(text)))
        if n > 1000:
            big[name] = n
    assert not big, big


_SECTIONS = ("Returns\n-------", "Yields\n------", "Raises\n------", "Notes\n-----",
             "Examples\n--------", "See Also\n--------", "Other Parameters\n----------------")


def _returns_a_value(fn) -> bool:
    """Whether ``fn`` (an ast function) returns something other than None or yields (its own
    body, not nested functions or classes)."""
    stack = list(fn.body)
    while stack:
        node = stack.pop()
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef, ast.Lambda)):
            continue
        if isinstance(node, (ast.Yield, ast.YieldFrom)):
            return True
        if isinstance(node, ast.Return) and node.value is not None and not (
                isinstance(node.value, ast.Constant) and node.value.value is None):
            return True
        stack.extend(ast.iter_child_nodes(node))
    return False


def _numpydoc_problems(fn, where: str) -> list[str]:
    doc = ast.get_docstring(fn) or ""
    a = fn.args
    params = [x.arg for x in a.posonlyargs + a.args + a.kwonlyargs if x.arg not in ("self",
                                                                                  "cls")]
    params += [f"*{a.vararg.arg}"] if a.vararg else []
    params += [f"**{a.kwarg.arg}"] if a.kwarg else []
    out = []
    if params:
        if "Parameters\n----------" not in doc:
            out.append(f"{where}: no Parameters section")
        else:
            sec = doc.split("Parameters\n----------", 1)[1]
            for h in _SECTIONS:
                sec = sec.split(h, 1)[0]
            named = {n.strip() for line in sec.splitlines() if line and not line.startswith(" ")
                     for n in line.split(" : ")[0].split(":")[0].split(",")}
            out += [f"{where}: {p} not documented" for p in params
                    if p not in named and p.lstrip("*") not in named]
    if _returns_a_value(fn) and "Returns\n-------" not in doc and "Yields\n------" not in doc:
        out.append(f"{where}: no Returns section")
    return out


def test_every_public_function_documents_its_parameters_and_returns_numpydoc_style():
    # Every public function of every module (its __all__, else the names without a leading
    # underscore) and every public method of its public classes (not properties): a numpydoc
    # Parameters section naming each argument and a Returns (or Yields) section when it
    # returns a value, so that help() and the API pages say types, units and frames.
    bad = []
    for name, path in _module_names():
        if path.name.startswith("_") and path.name != "__init__.py":
            continue
        tree = ast.parse(path.read_text(encoding="utf-8"))
        exported = None
        for node in tree.body:
            if isinstance(node, ast.Assign) and any(getattr(t, "id", None) == "__all__"
                                                    for t in node.targets):
                try:
                    exported = set(ast.literal_eval(node.value))
                except ValueError:  # built by the package's lazy table
                    exported = None

        def public(n: str, exported=exported) -> bool:
            return not n.startswith("_") and (exported is None or n in exported)

        for node in tree.body:
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and public(node.name):
                bad += _numpydoc_problems(node, f"{name}.{node.name}")
            elif isinstance(node, ast.ClassDef) and public(node.name):
                for m in node.body:
                    if not isinstance(m, (ast.FunctionDef, ast.AsyncFunctionDef)) or \
                            m.name.startswith("_"):
                        continue
                    deco = [ast.unparse(d) for d in m.decorator_list]
                    if any(d in ("property", "cached_property", "functools.cached_property",
                                 "overload") or d.endswith(".setter") for d in deco):
                        continue
                    bad += _numpydoc_problems(m, f"{name}.{node.name}.{m.name}")
    assert not bad, f"{len(bad)} gaps: " + "; ".join(bad[:40])


def test_the_entry_points_document_every_parameter_numpydoc_style():
    # the top-level functions and the Case jobs: a Parameters section naming every argument
    # and a Returns section (numpydoc), so that help() and the API docs say units and types
    import inspect

    import flexrocket
    from flexrocket.case import Case

    funcs = [getattr(flexrocket, n) for n in ("load_case", "load_model", "read_model",
                                              "write_model", "reduce_model", "estimate",
                                              "load_vehicle")]
    funcs += [getattr(Case, n) for n in ("modes", "body", "with_fin_thickness", "stability",
                                         "sweep", "plant", "plants", "flutter",
                                         "flutter_margins", "flutter_thickness", "fly", "loads",
                                         "drop")]
    bad = []
    for f in funcs:
        doc = inspect.getdoc(f) or ""
        if "Parameters\n----------" not in doc or "Returns\n-------" not in doc:
            bad.append(f"{f.__qualname__}: no Parameters/Returns section")
            continue
        params = doc.split("Parameters\n----------", 1)[1].split("Returns\n-------", 1)[0]
        named = {n.strip() for line in params.splitlines()
                 if line and not line.startswith(" ")
                 for n in line.split(":")[0].split(",")}
        wanted = [p for p in inspect.signature(f).parameters if p not in ("self", "cls")]
        bad += [f"{f.__qualname__}: {p} not documented" for p in wanted if p not in named]
    assert not bad, bad
