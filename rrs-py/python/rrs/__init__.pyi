from rrs._rrs import ReplayStats as ReplayStats, Shaper as Shaper, __version__ as __version__

__all__ = ["ReplayStats", "Shaper", "__version__"]
