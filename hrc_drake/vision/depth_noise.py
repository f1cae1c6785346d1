"""Depth noise of a Kinect-v2-like time-of-flight camera (000 §5.1: "3 RGB-D cameras (Microsoft
Kinect)"; the paper gives no sensor model, so the one below is chosen and its numbers are said).

Per valid pixel of true depth z (Drake's noise-free rendering):
- axial noise, Gaussian along the pixel ray, σ(z) = sigma_0 + sigma_quad · (z − z_0)², growing
  with range (the quadratic form of Nguyen, Izadi & Lovell, "Modeling Kinect sensor noise",
  2012; defaults 1.5 mm at 0.5 m, 2.2 mm at 1.5 m, 3.1 mm at 2 m, 5.9 mm at 3 m: a conservative
  envelope of the ~1-3 mm reported for the Kinect v2 at 0.5-3 m),
- an optional constant range bias (`bias`, m; residual of the depth calibration; default 0),
- quantisation of the reported depth to `quantization` (the Kinect v2 streams millimetres),
- random dropout: each pixel is lost with probability `dropout` (a few percent),
- edge dropout: pixels next to a depth discontinuity larger than `edge_jump` are lost with
  probability `edge_dropout` (the sensor's mixed "flying pixels", removed by its driver's
  edge-aware filter).
Randomness comes from the numpy Generator passed in; `frame_rng` seeds it from (seed, camera,
frame) so a run is reproducible and each camera frame has independent noise.

`apply_depth_noise` works on a list of pixels (those kept by the crop, see
hrc_drake/vision/cloud.py) so that the cost scales with the points used, not the image size.
`DepthNoise` (hrc_drake/perception/depth_noise.py) is a LeafSystem applying the same model to a
whole ImageDepth32F (for viewing or logging noisy images; the camera network calls
`apply_depth_noise` directly). numpy only, no pydrake.
"""

from dataclasses import dataclass

import numpy as np

from hrc_drake.config import ConfigError


@dataclass
class DepthNoiseConfig:
    """Kinect-v2-like depth noise (see module docstring; all values chosen, SI units)."""

    enabled: bool = True
    sigma_0: float = 0.0015
    sigma_quad: float = 0.0007
    z_0: float = 0.5
    bias: float = 0.0
    quantization: float = 0.001
    dropout: float = 0.03
    edge_dropout: float = 1.0
    edge_jump: float = 0.05
    seed: int = 0

    def validate(self, prefix: str = "noise") -> None:
        """Raises ConfigError("<prefix>.<key>: ...") for the first invalid value. quantization 0
        = none; edge_jump must be > 0 (at 0 every pixel of a surface not facing the camera
        squarely would count as an edge)."""
        for name in ("sigma_0", "sigma_quad", "quantization"):
            v = getattr(self, name)
            if not np.isfinite(v) or v < 0:
                raise ConfigError(f"{prefix}.{name}: must be finite and >= 0 (got {v})")
        if not (np.isfinite(self.edge_jump) and self.edge_jump > 0):
            raise ConfigError(f"{prefix}.edge_jump: must be finite and > 0 m (got {self.edge_jump})")
        for name in ("dropout", "edge_dropout"):
            v = getattr(self, name)
            if not (0.0 <= v <= 1.0):
                raise ConfigError(f"{prefix}.{name}: a probability in [0, 1] (got {v})")
        for name in ("bias", "z_0"):
            if not np.isfinite(getattr(self, name)):
                raise ConfigError(f"{prefix}.{name}: must be finite (got {getattr(self, name)})")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ConfigError(f"{prefix}.seed: a random seed, an integer >= 0 (got {self.seed!r})")

    def sigma(self, z: np.ndarray) -> np.ndarray:
        """Axial standard deviation (m) at depth z (m)."""
        return self.sigma_0 + self.sigma_quad * (z - self.z_0) ** 2


def frame_rng(seed: int, camera: int, frame: int) -> np.random.Generator:
    """Independent, reproducible generator for one camera frame."""
    return np.random.default_rng([int(seed) & 0xFFFFFFFF, int(camera), int(frame)])


def edge_pixels(depth: np.ndarray, flat_index: np.ndarray, jump: float) -> np.ndarray:
    """True where pixel k (row-major index into `depth`) differs from a 4-neighbour by more than
    `jump`; an invalid neighbour (inf, 0, nan) counts as a jump; image borders count as edges.
    (Compiled: hrc_drake/vision/kernels.py edge_flags; `edge_pixels_reference` in numpy.)"""
    from hrc_drake.vision.kernels import edge_flags

    H, W = depth.shape
    return edge_flags(np.ascontiguousarray(depth).reshape(-1), H, W,
                      np.ascontiguousarray(flat_index, dtype=np.int64), float(jump))


def edge_pixels_reference(depth: np.ndarray, flat_index: np.ndarray, jump: float) -> np.ndarray:
    """`edge_pixels` in numpy (the reference of the compiled version)."""
    H, W = depth.shape
    d = depth.reshape(-1)
    k = np.asarray(flat_index, np.int64)
    z = d[k].astype(np.float64)
    col = k % W
    edge = (k < W) | (k >= (H - 1) * W) | (col == 0) | (col == W - 1)
    kk = np.where(edge, W + 1, k)  # any interior pixel; its result is overridden by `edge`
    for off in (-W, W, -1, 1):
        zn = d[kk + off].astype(np.float64)
        with np.errstate(invalid="ignore"):
            edge |= ~(np.abs(zn - z) <= jump)  # inf / nan neighbours count as a jump
    return edge


def apply_depth_noise(z: np.ndarray, flat_index: np.ndarray, depth: np.ndarray,
                      cfg: DepthNoiseConfig, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Noisy depth of the pixels `flat_index` (row-major into `depth`) whose true depth is z (M,).

    Returns (keep (M,) bool, z_noisy (M,) float64): the pixels that survive dropout and their
    measured depth. `depth` is the full true image (for the discontinuity test).
    """
    z = np.asarray(z, np.float64)
    if not cfg.enabled:
        return np.ones(len(z), bool), z
    keep = rng.random(len(z)) >= cfg.dropout
    if cfg.edge_dropout > 0.0:
        edge = edge_pixels(depth, flat_index, cfg.edge_jump)
        if cfg.edge_dropout >= 1.0:
            keep &= ~edge
        else:
            keep &= ~(edge & (rng.random(len(z)) < cfg.edge_dropout))
    zn = z + cfg.bias + cfg.sigma(z) * rng.standard_normal(len(z))
    if cfg.quantization > 0.0:
        zn = np.round(zn / cfg.quantization) * cfg.quantization
    return keep, zn
