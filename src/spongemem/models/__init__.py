"""Reduced models of the sponge's frictional memory and their fitting to F-I loops.

Every model exposes ``force(depth_path, reset=True) -> F_ind`` (N, force of the sample on the
indenter, positive up) along an indenter depth history (m, > 0 into the sample), then
``surface_depth()`` (m, residual depth under the indenter), ``params`` (dict, SI) and
``from_params(dict)``.  ``reset=True`` starts from the virgin (erased) state, which is P1;
``reset=False`` continues from the current state (P2 cycles, split over several calls).

* :class:`BlockModel` - the paper's block (eqs. 1-2), closed form and return mapping.
* :class:`ChainModel` - blocks coupled by shear springs under a flat punch.
* :class:`PreisachModel` - parallel Jenkins (spring + slider) ensemble, Masing/Preisach type.
"""
from spongemem.models.block import BlockModel, f_plate
from spongemem.models.chain import ChainModel
from spongemem.models.paths import cycle, cycle_observables, p1_paths, p2_path
from spongemem.models.preisach import PreisachModel

__all__ = ["BlockModel", "ChainModel", "PreisachModel", "f_plate", "cycle", "cycle_observables", "p1_paths",
           "p2_path"]
