"""The names of a stored simulation's data columns in every language OpenRocket writes them.

OpenRocket writes a flight's ``<databranch types="…">`` in the language of the user who ran
it (``Massa.``, ``Massa do propelente``, ``Schub``, …). `canonical_names` maps them to the
English names the rest of the import reads. The table is the vocabulary of OpenRocket's
translation bundles (``l10n/messages_*.properties``, keys ``FlightDataType.TYPE_*``, releases
15.03 to 24.12), each name kept only where it names one quantity.

Several translations of *Motor mass* (22.02 on) are those of 15.03's *Propellant mass*;
a column named by one of them is told apart by what it holds: the propellant burns to
nothing, the motor keeps its case.
"""

from __future__ import annotations

import numpy as np

COLUMN_NAMES: dict[str, tuple[str, ...]] = {
    'Time': (
        'Cas', 'Czas', 'Tempo', 'Temps', 'Tiempo', 'Tijd', 'Zeit', 'Время', 'Час', 'الوقت',
        '时间', '時間',
    ),
    'Altitude': (
        'Altezza', 'Altitud', 'Hoogte', 'Höhe', 'Nadmorská výška', 'Wysokość', 'Висота',
        'Высота', 'الإرتفاع', '高度',
    ),
    'Vertical velocity': (
        'Prędkość pionowa', 'Svislá rychlost', 'Velocidad vertical', 'Velocidade vertical',
        "Velocita' verticale", 'Verticale snelheid', 'Vertikalgeschwindigkeit',
        'Vitesse verticale', 'Вертикальна швидкість', 'Вертикальная скорость',
        'السرعة العمودية', '垂直方向速度', '垂直速度',
    ),
    'Total velocity': (
        'Celková rychlost', 'Gesamtgeschwindigkeit', 'Prędkość całkowita', 'Total 速度',
        'Totale snelheid', 'Velocidad total', 'Velocidade total', "Velocita' totale",
        'Vitesse totale', 'Загальна швидкість', 'Общая скорость', 'السرعة الكلية', '总速度',
    ),
    'Mass': (
        'Hmotnost', 'Masa', 'Massa', 'Massa.', 'Masse', 'Маса', 'Масса', 'الكتلة', '質量', '质量',
    ),
    'Motor mass': (
        'Motormassa', 'Маса двигуна', 'كتلة المحرك',
    ),
    'Propellant mass': (),
    'CG location': (
        'CG 重心位置', 'CG位置', 'Emplacement du CG', 'Localização do CG', 'Position vom CG',
        'Położenie ŚC', 'Situación del CG', 'Umístení težište', 'ZP locatie', 'posizione CG',
        'Позиція ЦГ', 'Положение ЦТ', 'موقع مركز الجاذبية',
    ),
    'Mach number': (
        'Liczba Macha', 'Mach-getal', 'Machovo císlo', 'Machzahl', 'Numero di Mach',
        'Número Mach', 'Número de Mach', 'Число Маха', 'رقمم ماخ', 'マッハ数', '马赫数',
    ),
    'Thrust': (
        'Empuje', 'Impulso', 'Poussée', 'Schub', 'Siła siągu', 'Spinta', 'Stuwkracht', 'Tah',
        'Сила тяги', 'Тяга', 'الدفع', '推力',
    ),
    'Drag coefficient': (
        'Brzdící koeficient', 'Coefficient de traînée', 'Coeficiente de arrasto',
        'Coeficiente de rozamiento', 'Luftwiderstandskoeffizient', 'WrijvingscoÃ«fficiÃ«nt',
        'Wrijvingscoëfficiënt', 'Współczynnik oporu', 'Коефіцієнт опору', 'معامل السحب',
        '抗力係数', '阻力系数',
    ),
    # the ground frame (15.03 on); older releases named a wind frame ("Position upwind"),
    # left out here
    'Position East of launch': (
        'Posición al este del lanzamiento', 'Positie ten Oosten van lancering',
        "Position à l'est du lancement", 'Posizione a est del lancio',
        'Posição a Este do lançamento', 'Pozice východně od startu',
        'Pozycja na wschód od startu', 'Позиція на захід від запуску',
        'الموضع الشرقي من الإطلاق',
    ),
    'Position North of launch': (
        'Posición al norte del lanzamiento', 'Positie ten Noorden van lancering',
        'Position au nord du lancement', 'Posizione a nord di lancio',
        'Posição Norte do lançamento', 'Pozice severně od startu',
        'Pozycja na północ od startu', 'Позиція на північ від запуску',
        'الموضع الشمالي من الإطلاق',
    ),
    'Angle of attack': (
        "Angle d'attaque", "Angolo d'attacco", 'Angriffswinkel', 'Invalshoek', 'Kąt natarcia',
        'Ángulo de ataque', 'Ângulo de ataque', 'Úhel nábehu', 'Кут атаки', 'Угол атаки', '攻角',
        '迎え角',
    ),
}
MOTOR_OR_PROPELLANT_MASS = (
    'Masa del propulsor', 'Massa do propelente', 'Masse du propergol',
    'Масса топлива', '推进剂质量', '軸方向慣性モーメント',
)


_LOOKUP = {name: canonical for canonical, names in COLUMN_NAMES.items()
           for name in (canonical, *names)}


def canonical_names(data: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """``data`` (column name → values) with every column OpenRocket can name also under its
    English name; an English name already present is never replaced.

    Parameters
    ----------
    data : dict of str to ndarray
        A stored simulation's columns, named as the file names them.

    Returns
    -------
    dict of str to ndarray
        A copy with the English aliases added (the same arrays, not copied); a column
        named by one of `MOTOR_OR_PROPELLANT_MASS` becomes ``Propellant mass`` when it burns
        to below 0.1 % of its first value, else ``Motor mass``.
    """
    out = dict(data)
    for name, values in data.items():
        key = name.strip()
        if key in MOTOR_OR_PROPELLANT_MASS:
            finite = values[np.isfinite(values)]
            burns_out = finite.size > 0 and finite[0] > 0 and finite.min() < 1e-3 * finite[0]
            key = "Propellant mass" if burns_out else "Motor mass"
        canonical = _LOOKUP.get(key)
        if canonical is not None and canonical not in out:
            out[canonical] = values
    return out


__all__ = ["COLUMN_NAMES", "MOTOR_OR_PROPELLANT_MASS", "canonical_names"]
