"""Scenarios: the TOML files that describe one run, their schema and their loader.

* :mod:`~cosim.scenarios.loader`: :class:`~cosim.scenarios.loader.Scenario`,
  :func:`~cosim.scenarios.loader.load_scenario`, :func:`~cosim.scenarios.loader.parse_scenario`;
* :mod:`~cosim.scenarios.schema`: validation of TOML tables, errors naming the key and the allowed range;
* :mod:`~cosim.scenarios.toml_writer`: the scenario as run, written back as TOML;
* ``default.toml``: the embedded default scenario, the paper's case (the one definition of it).
"""
