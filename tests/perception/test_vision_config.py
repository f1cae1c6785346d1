"""The vision configuration (hrc_drake/perception/vision_config.py): YAML round trip and validation
naming the offending key."""

from __future__ import annotations

import pytest
from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed

from hrc_drake.config import ConfigError
from hrc_drake.perception.vision_config import CameraConfig, CameraFaultConfig, VisionConfig


def test_vision_config_yaml_and_validation():
    text = yaml_dump_typed(VisionConfig())
    cfg = yaml_load_typed(schema=VisionConfig, data=text, defaults=VisionConfig())
    cfg.validate()
    assert len(cfg.camera_list()) == 3
    cfg = yaml_load_typed(schema=VisionConfig, data="""
cameras:
  - {name: left, position: [0.5, 1.4, 1.3], target: [0.75, 0, 0.25]}
  - {name: right, position: [0.5, -1.4, 1.3], target: [0.75, 0, 0.25]}
faults:
  - {camera: left, t_start: 1.0, t_end: 2.0}
  - {camera: all, t_start: 3.0, t_end: 3.5, kind: mask, region: [0.0, 0.0, 0.5, 1.0]}
""", defaults=VisionConfig())
    cfg.validate()
    assert [c.name for c in cfg.camera_list()] == ["left", "right"]

    def bad(key: str, **kw) -> None:
        c = VisionConfig(**{k: v for k, v in kw.items() if k in VisionConfig.__dataclass_fields__})
        for k, v in kw.items():
            if "." in k:
                obj, attr = k.split(".")
                setattr(getattr(c, obj), attr, v)
        with pytest.raises(ConfigError, match=key):
            c.validate()

    bad("vision.rate_hz", rate_hz=0.0)
    bad("vision.stale_time", stale_time=0.01)
    bad("vision.faults\\[0\\].camera", faults=[CameraFaultConfig(camera="nope")])
    bad("vision.faults\\[0\\].region", faults=[CameraFaultConfig(kind="mask", region=[0.5, 0, 0.2, 1])])
    bad("vision.cameras\\[0\\]", cameras=[CameraConfig(name="a", position=[0.75, 0, 2.0], target=[0.75, 0, 0.25])])
    bad("vision.noise.dropout", **{"noise.dropout": 1.5})
    bad("vision.registration.coarse_gate/fine_gate", **{"registration.fine_gate": 0.05})
    bad("vision.registration.min_coverage", **{"registration.min_coverage": 2.0})
