"""The browser viewer of ``footholds view`` (docs/viewer.md): a viser server showing a patch folder
(terrain, robot at touch-down, cells coloured by a mask or the cost, a clicked cell's CoM
trajectory and forces) or replaying a simulate folder's log.

The scene's content is plain data built without viser (:mod:`.folders` reads a folder,
:mod:`.colors`, :mod:`.mesh`, :mod:`.pose`, :mod:`.scene` and :mod:`.replay` turn it into
colours, triangles, robot poses and frames), so it is tested without a browser; :mod:`.urdf` and
:mod:`.server` are the only modules that import viser or yourdfpy (``pip install "footholds[view]"``),
inside their functions.
"""
