"""Small example scenes shipped with bezcore."""
from importlib import resources


def path(name: str) -> str:
    """File path of a shipped example: 'teapot', 'tor' (the torus) or 'tp_poly'."""
    f = resources.files(__name__) / f"{name}.bv"
    if not f.is_file():
        raise FileNotFoundError(f"no example scene '{name}' (have: teapot, tor, tp_poly)")
    return str(f)
