"""The MIP side: the footstep model, the solver-neutral model description, the direct encodings."""
from .model import Expr, Model
from .footstep import FootstepModel, build as build_footstep_model, FORMULATIONS
from .base import Encoding, RecursiveEncoding
from .direct import DirectEncoding
from .direct_tight import DirectTightEncoding

__all__ = ["Expr", "Model", "FootstepModel", "build_footstep_model", "FORMULATIONS",
           "Encoding", "RecursiveEncoding", "DirectEncoding", "DirectTightEncoding"]
