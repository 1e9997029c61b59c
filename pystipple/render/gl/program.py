"""GLSL 1.20 programs built from the files in ``glsl120/``.

Features are switched with ``#define`` lines inserted after ``#version``
(never by editing the source text), followed by a ``#line`` directive so
the driver's log still counts the file's own lines.  A failed compile or
link raises ShaderError with the stage, file, defines, the driver's log
and the source lines the log points at.
"""

from __future__ import annotations

import importlib.util
import re
from collections.abc import Mapping, Sequence
from functools import lru_cache
from pathlib import Path
from typing import Any

from ...errors import ShaderError

# Mesa: "0:12(5): error: ...", NVIDIA: "0(12) : error C0000: ..."
_LOG_LINE = re.compile(r"^\s*\d+[:(](\d+)[()]")
_DECLARED = re.compile(r"^\s*uniform\s+\w+\s+(\w+)", re.MULTILINE)


@lru_cache(maxsize=1)
def shader_dir() -> Path:
    """The folder of the shader sources: beside the package in a source tree, else package data."""
    package = Path(__file__).resolve().parents[2]
    # A source tree (or a copy of one) uses its own shaders, whatever is installed.
    for folder in (package.parent / "glsl120", package / "glsl120"):
        if (folder / "stipple.frag").is_file():
            return folder
    spec = importlib.util.find_spec("pystipple.glsl120")
    for location in (spec.submodule_search_locations or []) if spec else []:
        if (Path(location) / "stipple.frag").is_file():
            return Path(location)
    raise ShaderError("the glsl120 shader folder was not found (broken installation?)")


@lru_cache(maxsize=None)
def shader_source(name: str) -> str:
    path = shader_dir() / name
    if not path.is_file():
        raise ShaderError(f"no shader file {name!r} in {shader_dir()}")
    return path.read_text()


def with_defines(source: str, defines: Mapping[str, Any], name: str = "shader") -> str:
    """Insert ``#define`` lines after ``#version`` and keep the file's line numbers."""
    lines = source.splitlines()
    for index, line in enumerate(lines):
        stripped = line.strip()
        if stripped.startswith("#version"):
            break
        if stripped and not stripped.startswith("//"):
            raise ShaderError(f"{name}: #version must come first (found {stripped!r})")
    else:
        raise ShaderError(f"{name}: no #version line")
    inserted = []
    for key, value in sorted(defines.items()):
        if not re.fullmatch(r"[A-Za-z_]\w*", key):
            raise ShaderError(f"{name}: bad define name {key!r}")
        inserted.append(f"#define {key}" if value in (None, True) else f"#define {key} {value}")
    # GLSL before 3.30 numbers the line after "#line N" as N + 1.
    resume = [f"#line {index + 1}"] if inserted else []
    return "\n".join(lines[:index + 1] + inserted + resume + lines[index + 1:]) + "\n"


def numbered_excerpt(source_lines: Sequence[str], log: str, context: int = 1) -> str:
    """The file's lines the driver's log points at, numbered, with a little context."""
    wanted: set[int] = set()
    for entry in log.splitlines():
        match = _LOG_LINE.match(entry)
        if match:
            line = int(match.group(1))
            wanted.update(range(line - context, line + context + 1))
    out = []
    for number in sorted(wanted):
        if 1 <= number <= len(source_lines):
            out.append(f"{number:4d} | {source_lines[number - 1]}")
    return "\n".join(out)


def _compile(GL: Any, stage: str, name: str, source: str, defines: Mapping[str, Any]) -> int:
    kind = GL.GL_VERTEX_SHADER if stage == "vertex" else GL.GL_FRAGMENT_SHADER
    shader = GL.glCreateShader(kind)
    GL.glShaderSource(shader, with_defines(source, defines, name))
    GL.glCompileShader(shader)
    if not GL.glGetShaderiv(shader, GL.GL_COMPILE_STATUS):
        log = GL.glGetShaderInfoLog(shader)
        log = log.decode(errors="replace") if isinstance(log, bytes) else str(log)
        GL.glDeleteShader(shader)
        raise ShaderError(
            f"{stage} shader {name} failed to compile (defines: {_fmt(defines)})\n"
            f"{log.strip()}\n{numbered_excerpt(source.splitlines(), log)}")
    return shader


def _fmt(defines: Mapping[str, Any]) -> str:
    return ", ".join(sorted(defines)) or "none"


class ShaderProgram:
    """A linked program with its active uniforms looked up once."""

    def __init__(self, vertex: str, fragment: str,
                 defines: Mapping[str, Any] | None = None) -> None:
        from OpenGL import GL  # OpenGL only after render.gl.binding chose the platform

        self._GL = GL
        self.files = (vertex, fragment)
        self.defines = dict(defines or {})
        sources = (shader_source(vertex), shader_source(fragment))
        shaders = [_compile(GL, "vertex", vertex, sources[0], self.defines),
                   _compile(GL, "fragment", fragment, sources[1], self.defines)]
        program = GL.glCreateProgram()
        for shader in shaders:
            GL.glAttachShader(program, shader)
        GL.glLinkProgram(program)
        for shader in shaders:
            GL.glDetachShader(program, shader)
            GL.glDeleteShader(shader)
        if not GL.glGetProgramiv(program, GL.GL_LINK_STATUS):
            log = GL.glGetProgramInfoLog(program)
            log = log.decode(errors="replace") if isinstance(log, bytes) else str(log)
            GL.glDeleteProgram(program)
            raise ShaderError(f"program {vertex} + {fragment} failed to link "
                              f"(defines: {_fmt(self.defines)})\n{log.strip()}")
        self.handle = program
        self.declared = set(_DECLARED.findall(sources[0])) | set(_DECLARED.findall(sources[1]))
        self.uniforms = self._active_uniforms()
        self._last: dict[str, Any] = {}

    def _active_uniforms(self) -> dict[str, tuple[int, int]]:
        GL = self._GL
        found = {}
        for index in range(GL.glGetProgramiv(self.handle, GL.GL_ACTIVE_UNIFORMS)):
            name, size, kind = GL.glGetActiveUniform(self.handle, index)
            name = name.decode() if isinstance(name, bytes) else str(name)
            name = name.split("[")[0]
            found[name] = (GL.glGetUniformLocation(self.handle, name), int(kind))
        return found

    def use(self) -> None:
        self._GL.glUseProgram(self.handle)

    def set_uniforms(self, **values: Any) -> None:
        """Set uniforms by name; the program must be in use.

        A name the sources never declare raises ShaderError.  A declared one
        the driver optimised away (or a define compiled out) is skipped.
        Unchanged values are not sent again.
        """
        GL = self._GL
        for name, value in values.items():
            entry = self.uniforms.get(name)
            if entry is None:
                if name not in self.declared:
                    raise ShaderError(f"{self.files[1]}: no uniform named {name!r}")
                continue
            key = value if isinstance(value, (int, float)) else tuple(value)
            if self._last.get(name) == key:
                continue
            self._last[name] = key
            location, kind = entry
            if kind == GL.GL_FLOAT:
                GL.glUniform1f(location, float(value))
            elif kind in (GL.GL_INT, GL.GL_SAMPLER_2D, GL.GL_BOOL):
                GL.glUniform1i(location, int(value))
            elif kind == GL.GL_FLOAT_VEC2:
                GL.glUniform2f(location, *map(float, value))
            elif kind == GL.GL_FLOAT_VEC3:
                GL.glUniform3f(location, *map(float, value))
            elif kind == GL.GL_FLOAT_VEC4:
                GL.glUniform4f(location, *map(float, value))
            else:
                raise ShaderError(f"{self.files[1]}: uniform {name!r} has a type pystipple "
                                  f"does not set ({kind})")

    def delete(self) -> None:
        if self.handle:
            self._GL.glDeleteProgram(self.handle)
            self.handle = 0
