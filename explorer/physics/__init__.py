"""Cable models and platform statics (numpy and numba only: no I/O, no plotting)."""

from .catenary import CableState, cable_state, catenary, catenary_from_length, straight
from .elastic import ElasticState, elastic_catenary
from .robot import STANDARD_GRAVITY, Environment, Obstacle, Robot

__all__ = ["CableState", "ElasticState", "Environment", "Obstacle", "Robot", "STANDARD_GRAVITY",
           "cable_state", "catenary", "catenary_from_length", "elastic_catenary", "straight"]
