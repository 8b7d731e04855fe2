"""Which terms the wheel-soil model includes: the paper's model, or the extended one."""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class ModelOptions:
    """Switches of the terms beyond the paper (terrain.extended_terms).

    Parameters
    ----------
    bulldozing : bool
        Bekker's bulldozing resistance of the bow wave.
    side_walls : bool
        Friction of the tire's side walls in the rut.
    slip_sinkage : bool
        Sinkage growing with slip (deeper rut, more compaction).
    name : str
        Label written into summaries.
    """

    bulldozing: bool = False
    side_walls: bool = False
    slip_sinkage: bool = False
    name: str = "custom"

    @property
    def any(self) -> bool:
        """True if any term beyond the paper is on."""
        return self.bulldozing or self.side_walls or self.slip_sinkage


#: Named models: the paper's (default, every extra term off) and the extended one.
MODELS = {
    "paper": ModelOptions(name="paper"),
    "extended": ModelOptions(bulldozing=True, side_walls=True, slip_sinkage=True,
                             name="extended"),
}


def get_model(model) -> ModelOptions:
    """ModelOptions from a name in MODELS or a ModelOptions; else ValueError."""
    if isinstance(model, ModelOptions):
        return model
    try:
        return MODELS[model]
    except (KeyError, TypeError):
        raise ValueError(f"model = {model!r} is unknown; valid models: "
                         f"{', '.join(MODELS)}") from None
