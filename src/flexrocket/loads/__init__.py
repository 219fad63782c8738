"""Structural loads of the flexible flight: internal loads at body stations by force
summation (`summation`, from the FE mass matrix, the nodes and the flight's motion), the cuts
they are taken at (`cuts`), and the flight's loads with their envelopes (`flight`)."""
