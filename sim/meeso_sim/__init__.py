"""meeso_sim: the reduced MEESo gait simulator, its actuator chain and the paper's experiments.

Modules: params (every physical value and its provenance), magnetics (point dipoles), magnet
(the rotating actuator), sensor (the MLX90393's view of it), actuator_chain (DAC -> LM675 ->
IPMC), gait (the quasi-static two-feet model), controllers (ideal laws / native firmware),
experiments (sweeps, Table 1), scenario (`meeso bench run`), bench_model (for meeso.vbench).
"""

__all__ = ["__version__"]
__version__ = "0.1.0"
