"""AE reporters that run inside a simulation: the energy recorder and the online detectors.

Names are loaded on first use (``lazy_loader``), so importing the package costs nothing.
"""

import lazy_loader as _lazy

__getattr__, __dir__, __all__ = _lazy.attach(
    __name__,
    submod_attrs={
        "recorder": ["AERecorder", "Recording"],
        "recorder_plugin": ["PluginAERecorder"],
        "online": ["OnlineAE"],
        "online_plugin": ["PluginOnlineAE"],
        "neighbourhoods": ["BreakNeighbourhoods"],
    },
)
