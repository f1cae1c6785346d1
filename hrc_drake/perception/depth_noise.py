"""DepthNoise: the depth noise model of hrc_drake/vision/depth_noise.py (Kinect-v2-like: axial
Gaussian noise growing with range, bias, quantisation, random and edge dropout; 000 §5.1) applied
to a whole ImageDepth32F, for viewing or logging noisy images (the camera network applies the
model to the cropped pixels directly, hrc_drake/vision/cloud.py).
"""

from __future__ import annotations

import numpy as np
from pydrake.common.value import Value
from pydrake.systems.framework import LeafSystem
from pydrake.systems.sensors import ImageDepth32F

from hrc_drake.vision.depth_noise import DepthNoiseConfig, apply_depth_noise, frame_rng


class DepthNoise(LeafSystem):
    """ImageDepth32F -> noisy ImageDepth32F with `DepthNoiseConfig` (lost pixels = 0, "no data").

    Input "depth_image", output "depth_image". The generator is seeded from (seed, camera, frame)
    with frame = round(t / period), so the output is a function of the context time.
    """

    def __init__(self, cfg: DepthNoiseConfig, width: int, height: int, camera: int = 0,
                 period: float = 1.0 / 30.0) -> None:
        super().__init__()
        self._cfg = cfg
        self._camera = int(camera)
        self._period = float(period)
        self._in = self.DeclareAbstractInputPort("depth_image", Value(ImageDepth32F(width, height)))
        self.DeclareAbstractOutputPort("depth_image", lambda: Value(ImageDepth32F(width, height)), self._calc)

    def _calc(self, context, output) -> None:
        img = self._in.Eval(context)
        d = np.array(img.data, copy=True).reshape(img.height(), img.width())
        k = np.flatnonzero(np.isfinite(d) & (d > 0))
        frame = int(round(context.get_time() / self._period))
        keep, zn = apply_depth_noise(d.reshape(-1)[k], k, d, self._cfg,
                                     frame_rng(self._cfg.seed, self._camera, frame))
        out = np.zeros_like(d)
        out[~np.isfinite(d)] = np.inf
        out.reshape(-1)[k[keep]] = zn[keep]
        o = output.get_mutable_value()
        o.mutable_data[:] = out.reshape(o.mutable_data.shape).astype(np.float32)
