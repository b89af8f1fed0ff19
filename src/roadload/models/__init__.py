"""roadload.models: applications built from the reusable models (as Chrono keeps its HMMWV in
``chrono_models``): a particular machine, its data file, its modes and ride runs.

* :mod:`roadload.models.wheel_loader`: the suspended wheel loader (four-body frame and boom, gas-spring
  struts, tyres) of the wheel-loader ride study (Rehnberg2008).
"""
