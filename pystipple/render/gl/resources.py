"""GLResources: every GL object of one context, made once and freed with the context.

A window's context makes its own; a caller that draws with its own context
adopts one (``GLResources()`` while that context is current) and calls
``release()`` before destroying it.  Programs are compiled once per set of
``#define``s, a tone texture is uploaded once per content (its ``uid``), a
mapper's arrays once per mapper; nothing GL lives in module globals.  CPU
work beside the drawing (the line worker) is the context's, not these
resources' (``render.workers``).
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Iterable
from typing import TYPE_CHECKING, Any, Protocol, TypeVar

from ..styles import FRAGMENT_SHADER, VERTEX_SHADER
from .binding import current_context_key

if TYPE_CHECKING:
    from ...texture.tone_texture import ToneTexture
    from ..mapper import StippleMapper
    from .framebuffer import Framebuffer
    from .mapper import MeshBuffers
    from .program import ShaderProgram

T = TypeVar("T")


class KeyedContext(Protocol):
    """What resources need of their context (``context.Context``, which makes them)."""

    @property
    def key(self) -> tuple[str, int]: ...


class GLResources:
    def __init__(self, context: KeyedContext | None = None) -> None:
        self.context = context
        self.key = context.key if context is not None else current_context_key()
        # (vertex, fragment, defines) -> ShaderProgram
        self._programs: dict[tuple[str, str, tuple[str, ...]], ShaderProgram] = {}
        # key -> an object made of the above (a configured StippleProgram), made once
        self._shared: dict[Hashable, Any] = {}
        self._textures: dict[int, int] = {}  # ToneTexture uid -> texture name
        self._meshes: dict[int, MeshBuffers] = {}  # StippleMapper uid -> MeshBuffers
        self._framebuffers: list[Framebuffer] = []
        self.compiles = 0            # programs compiled so far (tests read it)
        self.released = False

    def _check(self) -> None:
        if self.released:
            from ...errors import ContextError

            raise ContextError("these GL resources were released with their context")

    def program(self, fragment: str, defines: Iterable[str] = (),
                vertex: str = VERTEX_SHADER) -> ShaderProgram:
        """The linked program of ``vertex`` + ``fragment`` with ``defines``, compiled once."""
        from .program import ShaderProgram

        self._check()
        key = (vertex, fragment, tuple(sorted(defines)))
        found = self._programs.get(key)
        if found is None:
            found = ShaderProgram(vertex, fragment, dict.fromkeys(key[2]))
            self._programs[key] = found
            self.compiles += 1
        return found

    def shared(self, key: Hashable, make: Callable[[], T]) -> T:
        """The object ``make()`` made for ``key`` in this context, made on the first call.

        For objects built from this context's programs and textures (a configured
        ``StippleProgram``): they hold no GL names of their own, so they are only forgotten
        on release."""
        self._check()
        if key not in self._shared:
            self._shared[key] = make()
        found: T = self._shared[key]
        return found

    def shader_for(self, style: str, defines: Iterable[str]) -> ShaderProgram:
        return self.program(FRAGMENT_SHADER[style], defines)

    def texture(self, tone_texture: ToneTexture) -> int:
        """The texture name holding ``tone_texture``'s grey levels, uploaded once."""
        from .texture import upload_tone_texture

        self._check()
        name = self._textures.get(tone_texture.uid)
        if name is None:
            name = upload_tone_texture(tone_texture)
            self._textures[tone_texture.uid] = name
        return name

    def mesh(self, mapper: StippleMapper) -> MeshBuffers:
        """The MeshBuffers of ``mapper`` (a StippleMapper), uploaded once."""
        from .mapper import MeshBuffers

        self._check()
        found = self._meshes.get(mapper.uid)
        if found is None:
            found = MeshBuffers(mapper)
            self._meshes[mapper.uid] = found
        return found

    def forget_mesh(self, mapper: StippleMapper) -> None:
        """Free ``mapper``'s buffers now rather than with the context."""
        found = self._meshes.pop(mapper.uid, None)
        if found is not None:
            found.delete()

    def framebuffer(self, width: int, height: int,
                    colors: Iterable[str] = ("rgba8",)) -> Framebuffer:
        """A new framebuffer with depth, freed with the context (or by ``delete()``)."""
        from .framebuffer import Framebuffer

        self._check()
        fbo = Framebuffer(width, height, colors)
        self._framebuffers.append(fbo)
        return fbo

    def counts(self) -> dict[str, int]:
        return {"programs": len(self._programs), "textures": len(self._textures),
                "meshes": len(self._meshes), "framebuffers": len(self._framebuffers)}

    def release(self) -> None:
        """Delete every object (the context must be current); idempotent."""
        if self.released:
            return
        from OpenGL import GL  # OpenGL only after render.gl.binding chose the platform

        for fbo in self._framebuffers:
            fbo.delete()
        for buffers in self._meshes.values():
            buffers.delete()
        if self._textures:
            GL.glDeleteTextures(list(self._textures.values()))
        for program in self._programs.values():
            program.delete()
        self._framebuffers, self._meshes, self._textures = [], {}, {}
        self._programs, self._shared = {}, {}
        self.released = True
