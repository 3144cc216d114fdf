"""pbd: learning constraint-based manipulation strategies from human demonstrations.

Implements the system of R. Jäkel, *Learning of Generalized Manipulation Strategies in Service
Robotics* (PhD thesis, KIT 2013). Subpackages, one concept each:

``pbd.spatial``      rigid transforms, rotation vectors (SORA, §3.1.2), the e23 frame
``pbd.regions``      constraint regions (§3.1.3)
``pbd.constraints``  constraint types (§3.1.2)
``pbd.graph``        strategy graphs, YAML I/O, operators and metrics (§3.2, App. B)
"""

from pbd._errors import PbdError, SchemaError, ValidationError

__version__ = "0.1.0"

__all__ = ["PbdError", "SchemaError", "ValidationError", "__version__"]
