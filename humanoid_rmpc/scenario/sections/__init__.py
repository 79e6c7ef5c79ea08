"""The tables of a scenario file, one module each: its fields (declared once, see
:mod:`humanoid_rmpc.scenario.spec`), its reader and the rules that tie its fields together."""
