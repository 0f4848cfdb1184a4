"""The surface reflection parameters of one material (no numpy: the command line's
option parsing reads the defaults without loading the pipeline)."""

from __future__ import annotations

from termshade.classcache import dataclass
from termshade.renamed import old_keyword, warn_renamed


@old_keyword("specular", "specular_coefficient")
@dataclass(frozen=True)
class Material:
    """Surface reflection parameters of docs/spec/shading.md §2.

    Attributes
    ----------
    color : tuple of 3 float
        c, RGB in [0, 1].
    k : float
        Factor in (0, 1]: rho_a = rho_d = k * c.
    specular_coefficient : float
        rho_s, the same for all channels (the old name ``specular`` is still
        read, with a DeprecationWarning).
    exponent : float
        f, the specular exponent.
    name : str
        The material's name (MTL ``newmtl``), for display only.
    """

    color: tuple[float, float, float] = (0.8, 0.5, 0.2)
    k: float = 1.0
    specular_coefficient: float = 0.5
    exponent: float = 20.0
    name: str = "default"

    @property
    def specular(self) -> float:
        """Deprecated: :attr:`specular_coefficient`."""
        warn_renamed("Material.specular", "Material.specular_coefficient")
        return self.specular_coefficient
