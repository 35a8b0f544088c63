"""Seeing the robot: projections (numpy), pictures and GIFs (matplotlib/Pillow, extra
``plot``), and a self-contained interactive HTML view.

* :mod:`r3kin.render.projection` — camera, look-at, central projection, plan/side views.
* :mod:`r3kin.render.draw` — silhouettes, TCP paths, animated GIFs (lazy matplotlib).
* :mod:`r3kin.render.html` — the HTML page with a slider per joint and FK in JavaScript.
* :mod:`r3kin.render.protocol` — reading the motion protocols of ``r3kin path``.

Nothing here is imported by the kinematics core.
"""
