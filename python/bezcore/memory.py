"""How much memory a call may take: asked before large allocations, so that a request past the
machine gives a clear error rather than NumPy's MemoryError half way (or the OOM killer)."""


def available_memory():
    """Bytes the kernel can give without swapping (Linux's MemAvailable), or None where unknown."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return None


def check_fits(need_bytes, what, advice):
    """ValueError when `need_bytes` pass 80% of the available memory: "`what` needs about X
    GiB; Y GiB is available; `advice`"."""
    avail = available_memory()
    if avail is not None and need_bytes > 0.8 * avail:
        raise ValueError(f"{what} needs about {need_bytes / 2**30:.1f} GiB; {avail / 2**30:.1f} GiB is available; "
                         f"{advice}")


__all__ = ["available_memory", "check_fits"]
