"""Parameter sets: frozen dataclasses, TOML loading and validation, packing for the kernels."""

from hydrohex.parameters.export import save_parameters, to_toml
from hydrohex.parameters.loader import (
    load_parameters,
    parameters_from_dict,
    parameters_from_toml,
)
from hydrohex.parameters.machine import (
    Environment,
    Geometry,
    Legs,
    MachineParameters,
    ParameterError,
    Platform,
    Stroke,
)
from hydrohex.parameters.pack import pack_mechanics

__all__ = [
    "Environment",
    "Geometry",
    "Legs",
    "MachineParameters",
    "ParameterError",
    "Platform",
    "Stroke",
    "load_parameters",
    "pack_mechanics",
    "parameters_from_dict",
    "parameters_from_toml",
    "save_parameters",
    "to_toml",
]
