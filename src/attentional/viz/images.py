"""Writing images to disk, atomically."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from attentional.io import atomic_path


def save_png(image: np.ndarray, path: str | Path) -> None:
    """Write an RGB uint8 array as a PNG (through a temporary file, then rename)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    with atomic_path(path, suffix=".png") as tmp:
        plt.imsave(tmp, image)
