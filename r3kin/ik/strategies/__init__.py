"""The IK strategies, siblings: each module registers its strategies with
:func:`r3kin.ik.dispatch.register` and builds on the shared IK layer only (the dispatcher's
types, options, names, the closed-form families and their structure detection, the seed
library, the limit wrap), on :mod:`r3kin.geometry` and :mod:`r3kin.kernels` — never on
another strategy's module. What happens when a strategy cannot answer a target is the
dispatcher's business (docs/ik-general.md).

The registry table (:data:`REGISTRY`): module, the strategies it registers, what they do.
The dispatcher imports the modules on the first IK request.
"""

from __future__ import annotations

#: module (under ``r3kin.ik.strategies``) -> (strategy names, one line on what they are).
REGISTRY: dict[str, tuple[tuple[str, ...], str]] = {
    "scara": (("scara", "left", "right"),
              "the paper's SCARA closed form in top view (docs/ik-strategies.md)"),
    "planar": (("parallel-plane", "convex", "concave", "zigzag-a", "zigzag-b", "parallel",
                "telescope", "semi-automatic"),
               "the paper's parallel-plane snap with its silhouettes (docs/ik-strategies.md)"),
    "numeric": (("numeric",),
                "box-constrained Levenberg-Marquardt with restarts from a seed library, "
                "any chain (docs/ik-general.md)"),
    "analytic": (("analytic",),
                 "closed forms of the 6R families detected from the table "
                 "(docs/ik-general.md)"),
    "redundant": (("redundant",),
                  "7-axis arms: one joint held, the six others in closed form "
                  "(docs/ik-redundant.md)"),
    "search": (("search",),
               "1-D search for 6R arms with two end axes meeting and no closed form "
               "(docs/ik-search.md)"),
}

__all__ = ["REGISTRY"]
