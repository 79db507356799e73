"""The three.js library for the offline report page, taken from the installed trimesh package.

trimesh ships an offline three.js viewer (``trimesh/resources/templates/viewer.zip``): one HTML
template with three.js, its TrackballControls and GLTFLoader inlined in a ``<script>`` and no
CDN reference. The report embeds that script (the library part only, not trimesh's page code),
so the page needs no network and no server. If a future trimesh changes the template so the
library part cannot be cut out, :func:`three_js` raises :class:`ThreeJsUnavailableError` and the
report falls back to trimesh's own complete page (``scene_to_html``) in an ``iframe``.
"""

from __future__ import annotations

import functools


class ThreeJsUnavailableError(RuntimeError):
    """The installed trimesh's viewer template does not contain a usable three.js."""


_ENDS = ("THREE.GLTFLoader=GLTFLoader;})();", "var camera,controls,scene,renderer,tracklight;")


@functools.lru_cache(maxsize=1)
def _template() -> str:
    from trimesh import resources, util

    archive = util.decompress(resources.get_bytes("templates/viewer.zip"), file_type="zip")
    return archive["viewer.html.template"].read().decode("utf-8")


@functools.lru_cache(maxsize=1)
def three_js() -> str:
    """The JavaScript source of three.js (global ``THREE``) with ``THREE.TrackballControls``,
    as inlined in trimesh's offline viewer template. Raises ThreeJsUnavailableError."""
    try:
        t = _template()
    except Exception as e:  # missing resource, bad archive: report it as unavailable
        raise ThreeJsUnavailableError(f"trimesh viewer template unavailable: {e}") from e
    start = t.find("<script>")
    if start < 0:
        raise ThreeJsUnavailableError("trimesh viewer template: no inline <script>")
    start += len("<script>")
    for marker in _ENDS:
        end = t.find(marker, start)
        if end >= 0:
            if marker.startswith("THREE.GLTFLoader"):
                end += len(marker)
            js = t[start:end]
            break
    else:
        raise ThreeJsUnavailableError("trimesh viewer template: three.js end not found")
    if "TrackballControls" not in js or "WebGLRenderer" not in js or "</script" in js:
        raise ThreeJsUnavailableError("trimesh viewer template: unexpected three.js bundle")
    return js


def trimesh_scene_html(scene: object) -> str:
    """trimesh's complete offline page for a ``trimesh.Scene`` (three.js inlined, GLB in
    base64): the fallback 3D view."""
    from trimesh.viewer.notebook import scene_to_html

    return scene_to_html(scene)
