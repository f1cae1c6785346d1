"""Small signal adapters: pose smoothing, poses as vectors, the minimum of validity flags."""
