"""Offscreen rendering: RGB, and depth plus segmentation from one extra pass.

MuJoCo's own ``Renderer`` spends one full pass per output; here depth and segmentation come
from a single segmentation pass (the depth buffer of an ID-colour pass is exact), so a view
with everything costs two passes, not three. That pass may draw other geoms than the colour
pass: furniture's exact primitives instead of the merged meshes the colour pass draws, so depth
and segmentation are those of the exact shapes, as without merging.
"""

from __future__ import annotations

import contextlib
import os
import threading
from typing import Any

import numpy as np

from brainnav.errors import SimulatorError
from brainnav.sim._mujoco import mujoco

_THREAD = threading.local()


def _gl_context(width: int, height: int) -> Any:
    """This thread's OpenGL context, made on first use and kept for every later renderer.

    Opening a context, and warming the CPU driver's shader compiler in it, costs 0.1-0.2 s: an
    evaluation that builds a world per episode paid it every episode. Each renderer keeps its
    own MuJoCo context (framebuffers, textures, meshes) inside the shared one, and draws into
    its own offscreen framebuffer, so the GL context's own size does not matter. A context is
    current in one thread only, hence one per thread; and one per process: a worker forked
    from a process that had one must not use the parent's.
    """
    gl = getattr(_THREAD, "gl", None)
    if gl is None or _THREAD.pid != os.getpid():
        from mujoco import gl_context

        gl = gl_context.GLContext(width, height)
        _THREAD.gl, _THREAD.pid = gl, os.getpid()
    gl.make_current()
    return gl


class OffscreenRenderer:
    """Renders named cameras of one model at a fixed size."""

    def __init__(self, model: Any, width: int, height: int, geomgroup: tuple[int, ...],
                 segment_groups: tuple[int, ...] | None = None,
                 colour_only: np.ndarray | None = None) -> None:
        """``segment_groups``: the geom groups of the depth and segmentation pass (those of
        the colour pass if None); ``colour_only``: ids of geoms that pass leaves out."""
        self._model = model
        self._groups = tuple(geomgroup)
        self._segment_groups = tuple(segment_groups or geomgroup)
        self._colour_only = (np.zeros(0, dtype=np.int64) if colour_only is None
                             else np.asarray(colour_only, dtype=np.int64))
        self._colour_alpha = model.geom_rgba[self._colour_only, 3].copy()
        self.width = width
        self.height = height
        try:
            self._gl = _gl_context(width, height)
            self._context = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_100.value)
        except Exception as error:  # the GL backends raise many unrelated types
            raise SimulatorError(
                f"cannot open an offscreen rendering context ({error}); set MUJOCO_GL to egl "
                "or osmesa (apt-get install libosmesa6)"
            ) from error
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN.value, self._context)
        self._context.readDepthMap = mujoco.mjtDepthMap.mjDEPTH_ZEROFAR
        self._scene = mujoco.MjvScene(model, maxgeom=max(1000, model.ngeom * 2))
        self._option = mujoco.MjvOption()
        self._option.geomgroup[:] = geomgroup
        self._camera = mujoco.MjvCamera()
        self._camera.type = mujoco.mjtCamera.mjCAMERA_FIXED.value
        self._rect = mujoco.MjrRect(0, 0, width, height)
        self._rgb = np.empty((height, width, 3), dtype=np.uint8)
        self._depth = np.empty((height, width), dtype=np.float32)
        extent = model.stat.extent
        self._near = float(model.vis.map.znear * extent)
        self._far = float(model.vis.map.zfar * extent)

    def _update(self, data: Any, camera_id: int, groups: tuple[int, ...]) -> None:
        self._option.geomgroup[:] = groups
        self._camera.fixedcamid = camera_id
        mujoco.mjv_updateScene(self._model, data, self._option, None, self._camera,
                               mujoco.mjtCatBit.mjCAT_ALL.value, self._scene)

    def rgb(self, data: Any, camera_id: int) -> np.ndarray:
        self._update(data, camera_id, self._groups)
        return self._draw()

    def _activate(self) -> None:
        """Make this renderer's framebuffer the target: another renderer in the same GL
        context may have bound its own since."""
        self._gl.make_current()
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN.value, self._context)

    def _draw(self) -> np.ndarray:
        self._activate()
        mujoco.mjr_render(self._rect, self._scene, self._context)
        mujoco.mjr_readPixels(self._rgb, None, self._rect, self._context)
        return np.flipud(self._rgb).copy()

    def depth_and_geoms(self, data: Any, camera_id: int) -> tuple[np.ndarray, np.ndarray]:
        """Metric depth (H, W) and the geom id seen at each pixel (H, W; -1 where none)."""
        self._activate()
        alpha = self._model.geom_rgba
        alpha[self._colour_only, 3] = 0.0  # the scene update skips geoms with zero alpha
        try:
            self._update(data, camera_id, self._segment_groups)
        finally:
            alpha[self._colour_only, 3] = self._colour_alpha
        flags = self._scene.flags
        segment, idcolor = mujoco.mjtRndFlag.mjRND_SEGMENT, mujoco.mjtRndFlag.mjRND_IDCOLOR
        flags[segment] = flags[idcolor] = 1
        try:
            mujoco.mjr_render(self._rect, self._scene, self._context)
            mujoco.mjr_readPixels(self._rgb, self._depth, self._rect, self._context)
        finally:
            flags[segment] = flags[idcolor] = 0
        code = (self._rgb[..., 0].astype(np.int64) + (self._rgb[..., 1].astype(np.int64) << 8)
                + (self._rgb[..., 2].astype(np.int64) << 16))
        ngeom = self._scene.ngeom
        table = np.full(ngeom + 2, -1, dtype=np.int32)
        for index in range(ngeom):
            geom = self._scene.geoms[index]
            if geom.segid >= 0 and geom.objtype == mujoco.mjtObj.mjOBJ_GEOM.value:
                table[geom.segid + 1] = geom.objid
        geoms = table[np.clip(code, 0, ngeom + 1)]
        # reversed-Z depth buffer (0 = far) to metres: undo the perspective projection
        near, far = self._near, self._far
        c_coef = 0.5 * (far + near) / (far - near) - 0.5
        d_coef = far * near / (far - near)
        raw = self._depth.astype(np.float64)
        metric = np.where(raw > 0, d_coef / (raw + c_coef), np.inf)  # nothing drawn: infinitely far
        return np.flipud(metric.astype(np.float32)).copy(), np.flipud(geoms).copy()

    def close(self) -> None:
        """Free this renderer's MuJoCo context; the thread's GL context stays for the next."""
        if getattr(self, "_gl", None) is not None:
            self._gl.make_current()
            self._context.free()
            self._gl = None

    def __del__(self) -> None:  # a renderer left open would leak its framebuffers
        with contextlib.suppress(Exception):
            self.close()
