"""BoundedCache (hrc_drake/bounded_cache.py): a memo that keeps its most recent entries only, as
the per-process memos of the workpiece model and the camera calibration use it (a campaign's
worker builds a new one per trial; unbounded, they filled 10 GB in 160 sanding trials)."""

import pytest

from hrc_drake.bounded_cache import BoundedCache


def test_builds_once_per_key_and_forgets_the_least_recently_used():
    built = []
    c = BoundedCache(2)
    get = lambda k: c.get_or_build(k, lambda: built.append(k) or k * 10)  # noqa: E731
    assert get(1) == 10 and get(1) == 10 and built == [1]
    get(2)
    get(1)                       # 1 used last: 2 is the oldest
    get(3)
    assert 1 in c and 3 in c and 2 not in c and len(c) == 2
    get(2)
    assert built == [1, 2, 3, 2]
    with pytest.raises(ValueError):
        BoundedCache(0)


def test_the_per_process_memos_are_bounded():
    from hrc_drake.perception import camera_calibration
    from hrc_drake.vision import workpiece_model

    for memo in (workpiece_model._CACHE, camera_calibration._CACHE):
        assert isinstance(memo, BoundedCache) and memo.max_entries <= 16
