"""Renderer: a camera, a light and actors, drawn into the current framebuffer."""

import numpy as np

from ..actor import Actor
from ..camera import Camera, box_corners
from ..lighting import Light
from ..styles import MEASUREMENT_STYLE, shader_defines
from ..tone import depth_range
from ...texture.tone_texture import default_texture


class Renderer:
    """Draws opaque actors first, then translucent ones back faces before front faces.

    Translucent actors are ordered so nested closed surfaces (a vessel inside
    a liver) blend correctly: back faces outermost-first (farthest corner
    first), then front faces innermost-first (farthest nearest point first).
    """

    def __init__(self, background=(1.0, 1.0, 1.0), texture=None):
        self.background = tuple(float(c) for c in background)
        self.camera = Camera()
        self.light = Light()
        self.actors = []
        self._texture = texture
        self.auto_clipping = True
        self.cluster_culling = True  # skip back-facing clusters of closed opaque meshes
        # ... and draw the rest nearest first, so hidden fragments fail the depth test early
        self.front_to_back = True
        self.last_frame = []

    @property
    def texture(self):
        if self._texture is None:
            self._texture = default_texture()
        return self._texture

    @texture.setter
    def texture(self, value):
        self._texture = value

    def add_actor(self, actor, **property_fields):
        if not isinstance(actor, Actor):
            actor = Actor(actor, **property_fields)
        self.actors.append(actor)
        return actor

    def remove_actor(self, actor):
        self.actors.remove(actor)

    def bounds(self):
        visible = [a.bounds for a in self.actors if a.visible]
        if not visible:
            return np.array([[-1.0] * 3, [1.0] * 3])
        stacked = np.stack(visible)
        return np.array([stacked[:, 0].min(axis=0), stacked[:, 1].max(axis=0)])

    def reset_camera(self):
        self.camera.reset(self.bounds())
        for actor in self.actors:
            actor.reset_levels()
        return self.camera

    # -- drawing -----------------------------------------------------------
    def advance_levels(self, height):
        """Fit the clipping range and advance every visible actor's cube levels by one frame.

        ``draw`` does this itself unless given ``states``; a renderer drawn in
        parts (``SplitWindow``) or tiles does it once per frame and hands the
        states to each part.
        """
        if self.auto_clipping:
            self.camera.reset_clipping_range(self.bounds())
        states = {}
        for actor in self.actors:
            if actor.visible:
                texture = actor.property.texture or self.texture
                state = actor.levels(texture.size).update(
                    self.camera.world_per_pixel(actor.center, height))
                actor.last_state = states[id(actor)] = state
        return states

    def draw(self, width, height, resources, style=None, part=None, states=None, tile=None):
        """Draw one frame into the bound framebuffer of size ``width`` x ``height``.

        ``resources`` is the GLResources of the current context (a window's
        ``context.resources``).  ``style`` overrides every actor's style
        (``attributes`` for the measurement pass).  ``part = (k, n)`` draws
        only the k-th of n slices of each opaque mesh, with the ``states``
        of ``advance_levels`` (sort-last rendering; see split_window).
        ``tile`` (an ``render.tiles.Tile`` of ``width`` x ``height``) draws
        that part of a larger image through an off-axis cut of its
        projection; give it the ``states`` of ``advance_levels`` for the
        whole image, so every tile has the same cube size and level.
        """
        from OpenGL import GL

        cam = self.camera
        if states is None:
            states = self.advance_levels(height)
        measuring = style == MEASUREMENT_STYLE
        # The measurement pass clears to zero: alpha 0 marks uncovered pixels.
        begin_pass(width, height, (0.0, 0.0, 0.0, 0.0) if measuring else (*self.background, 1.0))
        projection = cam.projection_matrix(width / height)
        if tile is not None:
            projection = tile.crop(cam.projection_matrix(tile.image_width / tile.image_height))
        GL.glLoadMatrixd(projection.T)
        view = cam.view_matrix()
        visible = [a for a in self.actors if a.visible]
        opaque = [a for a in visible if measuring or not a.property.translucent]
        translucent = [a for a in visible if not measuring and a.property.translucent]
        frame = []
        # -- line pass (silhouettes, feature lines), compiled and run only when asked for.
        # Its segments are worked out while the surfaces draw (see lines.start_segments).
        # A split frame draws it in its first part; the depth merge hides what the other
        # parts cover.  Lines of opaque structures go under the translucent ones, except
        # those that show through them (``Lines.through``, focus outlines).
        lined = not measuring and (part is None or part[0] == 0) \
            and any(a.property.lines is not None for a in visible)
        if lined:
            from .lines import draw_lines, start_segments

            # Line lengths and depth pulls are in pixels of the whole image, not the tile.
            line_height = tile.image_height if tile is not None else height
            pending = start_segments(self, line_height, visible)
        for actor in opaque:
            cull = actor.mapper.closed and not measuring
            if cull:
                GL.glEnable(GL.GL_CULL_FACE)
                GL.glCullFace(GL.GL_BACK)
            self._draw_actor(resources, actor, view, style, frame, skip_back_clusters=cull,
                             part=part, states=states)
            if cull:
                GL.glDisable(GL.GL_CULL_FACE)
        lines_counts = None
        if lined:
            lines_counts = draw_lines(self, resources, view, line_height, opaque, [], through=False,
                                      pending=pending)
        if translucent:
            GL.glEnable(GL.GL_BLEND)
            GL.glBlendFuncSeparate(GL.GL_SRC_ALPHA, GL.GL_ONE_MINUS_SRC_ALPHA,
                                   GL.GL_ONE, GL.GL_ONE_MINUS_SRC_ALPHA)
            GL.glDepthMask(GL.GL_FALSE)
            GL.glEnable(GL.GL_CULL_FACE)
            eye = cam.position
            far_corner = {id(a): _corner_distance(a.bounds, eye, max) for a in translucent}
            near_corner = {id(a): _corner_distance(a.bounds, eye, min) for a in translucent}
            GL.glCullFace(GL.GL_FRONT)  # back faces, outermost (farthest) first
            for actor in sorted(translucent, key=lambda a: -far_corner[id(a)]):
                self._draw_actor(resources, actor, view, style, frame, states=states)
            GL.glCullFace(GL.GL_BACK)  # front faces, innermost first
            for actor in sorted(translucent, key=lambda a: -near_corner[id(a)]):
                self._draw_actor(resources, actor, view, style, None, states=states)
            GL.glDisable(GL.GL_CULL_FACE)
            GL.glDepthMask(GL.GL_TRUE)
            GL.glDisable(GL.GL_BLEND)
        if lines_counts is not None:
            lines_counts.update(draw_lines(self, resources, view, line_height, opaque, translucent,
                                           through=True, pending=pending))
            for entry in frame:
                if entry["actor"] in lines_counts:
                    entry["lines"] = lines_counts[entry["actor"]]
        GL.glUseProgram(0)
        if part is None:
            self.last_frame = frame
        return frame

    def _draw_actor(self, resources, actor, view, style, frame, skip_back_clusters=False,
                    part=None, states=None):
        """Draw one actor with its cube state from ``states`` (``advance_levels``);
        ``frame`` (a list) gets its record, None for a second pass."""
        from OpenGL import GL

        prop = actor.property
        cam = self.camera
        texture = prop.texture or self.texture
        state = states[id(actor)]
        chosen = style or prop.style
        blend = state.blend_weight > 0.0
        round_dots = prop.round_dots(texture.size, state)
        defines = shader_defines(chosen, specular=prop.material.specular > 0.0,
                                 two_sided=prop.material.two_sided, orthographic=cam.orthographic,
                                 blend=blend, hit=prop.hit, tone=prop.tone,
                                 round_dots=round_dots)
        program = resources.stipple_program(chosen, texture, defines)
        GL.glMatrixMode(GL.GL_MODELVIEW)
        GL.glLoadMatrixd((view @ actor.model_matrix()).T)
        program.bind()
        program.set_object_uniforms(cube_size=state.cube_size, anchor=actor.mapper.anchor,
                                    grid_origin=prop.grid_origin,
                                    color=prop.color, opacity=prop.opacity,
                                    dot_opacity=prop.dot_opacity, light=self.light,
                                    material=prop.material, blend_cube_size=state.blend_cube_size,
                                    blend_weight=state.blend_weight,
                                    attribute_id=self.actors.index(actor) + 1, tone=prop.tone,
                                    depth_range=(depth_range(self.bounds(), view)
                                                 if prop.tone is not None else None))
        ranges = None
        if skip_back_clusters and self.cluster_culling:
            near = self.front_to_back
            if cam.orthographic:
                ranges = actor.mapper.draw_ranges(cull_direction=cam.direction_of_projection,
                                                  nearest_first=near)
            else:
                ranges = actor.mapper.draw_ranges(cull_eye=cam.position - actor.mapper.anchor,
                                                  nearest_first=near)
        if part is not None:
            ranges = actor.mapper.part_ranges(ranges, *part)
        buffers = resources.mesh(actor.mapper)
        attribute = None
        location = program.tone_location() if prop.tone is not None else -1
        if location >= 0:  # tone from shape: its terms made and uploaded once
            attribute = (location, buffers.tone_buffer(prop.tone.shape_key,
                                                       actor.mapper.tone_shape(prop.tone)))
        drawn = buffers.draw(ranges, attribute)
        if frame is not None:
            frame.append({"actor": actor.name, "faces": actor.mapper.face_count,
                                    "drawn_faces": drawn,
                                    "style": chosen, "cube_size": state.cube_size,
                                    "level": state.level, "ratio": state.ratio,
                                    "blend_weight": state.blend_weight,
                                    "dots": "round" if round_dots else "square"})


def begin_pass(width, height, clear_color):
    """Viewport, cleared colour and depth, and the fixed state every pass starts from;
    the projection matrix is left current for the caller to load."""
    from OpenGL import GL

    GL.glViewport(0, 0, width, height)
    GL.glClearColor(*clear_color)
    GL.glClear(GL.GL_COLOR_BUFFER_BIT | GL.GL_DEPTH_BUFFER_BIT)
    GL.glEnable(GL.GL_DEPTH_TEST)
    GL.glDepthFunc(GL.GL_LESS)
    GL.glDisable(GL.GL_BLEND)
    GL.glDisable(GL.GL_CULL_FACE)
    GL.glDepthMask(GL.GL_TRUE)
    GL.glFrontFace(GL.GL_CCW)
    GL.glMatrixMode(GL.GL_PROJECTION)


def _corner_distance(bounds, eye, pick):
    return float(pick(np.linalg.norm(box_corners(bounds) - eye, axis=1)))
