"""GLSL 1.20 -> GLSL ES 1.00 (WebGL 1): the browser's shaders, generated from ``glsl120/``.

The native program feeds the fixed-function built-ins (``gl_Vertex``,
``gl_ModelViewMatrix``, ...); WebGL has none, so each becomes an attribute or
a uniform of the same meaning, set by the page (``static/figure.js``).  The
``#define`` variants are the native ones (``render.styles.shader_defines``),
inserted by the native ``with_defines``, so the browser compiles the very
text the native driver does, less the built-ins and plus precision.  There is
no second copy of the stipple mathematics.
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Iterable, Mapping
from functools import lru_cache
from typing import Any

from ..errors import ShaderError
from ..render.gl.program import shader_source, with_defines
from ..render.styles import FRAGMENT_SHADER, STYLES, VERTEX_SHADER

LINES_VERTEX, LINES_FRAGMENT = "lines.vert", "lines.frag"
# The page's attribute and uniform names for the fixed-function built-ins.
ATTRIBUTES = {"gl_Vertex": "vec4(a_position, 1.0)", "gl_Normal": "a_normal"}
MATRICES = {"gl_ModelViewProjectionMatrix": "(u_projection * u_modelview)",
            "gl_ModelViewMatrix": "u_modelview", "gl_ProjectionMatrix": "u_projection",
            "gl_NormalMatrix": "u_normal_matrix"}
VERTEX_PRELUDE = """precision highp float;
attribute vec3 a_position;
attribute vec3 a_normal;
uniform mat4 u_modelview;
uniform mat4 u_projection;
uniform mat3 u_normal_matrix;
uniform float u_point_size;"""
FRAGMENT_PRELUDE = """#ifdef GL_FRAGMENT_PRECISION_HIGH
precision highp float;
#else
precision mediump float;
#endif"""
# What WebGL 1 has no counterpart for without extensions: such a variant is refused.
UNSUPPORTED = ("gl_FragData", "gl_LightSource", "gl_FrontMaterial", "gl_TexCoord",
               "gl_MultiTexCoord", "gl_Color", "texture2DLod", "gl_ModelViewMatrixInverse")
_WORD = r"\b{}\b"
_FEATURE = re.compile(r"(?:#\s*ifn?def\s+|defined\s*\(\s*)([A-Z_][A-Z0-9_]*)")


def translate(name: str, defines: Iterable[str] = ()) -> str:
    """The GLSL ES 1.00 text of ``glsl120/name`` with ``defines`` (names, as
    ``shader_defines`` gives them) inserted as the native program inserts them."""
    source = shader_source(name)
    vertex = name.endswith(".vert")
    text = with_defines(source, {d: None for d in defines}, name)
    for bad in UNSUPPORTED:
        if re.search(_WORD.format(bad), _active(text, set(defines))):
            raise ShaderError(f"{name}: {bad} has no WebGL 1 counterpart "
                              f"(defines: {', '.join(defines) or 'none'})")
    # The longest names first: gl_ModelViewProjectionMatrix before gl_ModelViewMatrix.
    for table in (MATRICES, ATTRIBUTES) if vertex else ():
        for old in sorted(table, key=len, reverse=True):
            text = re.sub(_WORD.format(old), table[old], text)
    lines = text.splitlines()
    if not lines[0].strip().startswith("#version"):  # with_defines checked there is one
        lines = [next(x for x in lines if x.strip().startswith("#version"))] + lines
    version_at = next(k for k, x in enumerate(lines) if x.strip().startswith("#version"))
    body = lines[version_at + 1:]
    prelude = VERTEX_PRELUDE if vertex else FRAGMENT_PRELUDE
    if vertex and name == LINES_VERTEX:
        # WebGL draws lines one pixel wide: the page adds discs of the line's width
        # at every chord's ends, as the native line pass adds them at the joints.
        body = _point_size(body)
    resume = [] if any(x.startswith("#line") for x in body) else [f"#line {version_at + 1}"]
    # The defines come before the prelude, so the precision block sees them; the
    # native #line after them keeps the driver's line numbers the file's own.
    defines_end = next((k for k, x in enumerate(body) if x.startswith("#line")), 0)
    out = ["#version 100", *body[:defines_end], prelude, *resume, *body[defines_end:]]
    return "\n".join(out) + "\n"


def _active(text: str, defined: set[str]) -> str:
    """The lines of ``text`` the preprocessor keeps with ``defined``, less comments (a
    name in a comment or a branch compiled out is not a use)."""
    text = re.sub(r"//[^\n]*|/\*.*?\*/", "", text, flags=re.S)
    kept: list[str] = []
    stack: list[tuple[bool, bool]] = []  # (this branch on, an earlier branch was taken)
    for line in text.splitlines():
        word = line.strip().split(None, 1)
        head, rest = (word[0], word[1] if len(word) > 1 else "") if word else ("", "")
        on = all(s[0] for s in stack)
        if head in ("#ifdef", "#ifndef", "#if"):
            value = _condition(head, rest, defined)
            stack.append((value, value))
        elif head == "#elif":
            value = not stack[-1][1] and _condition("#if", rest, defined)
            stack[-1] = (value, stack[-1][1] or value)
        elif head == "#else":
            stack[-1] = (not stack[-1][1], True)
        elif head == "#endif":
            stack.pop()
        elif on:
            kept.append(line)
    return "\n".join(kept)


def _condition(head: str, rest: str, defined: set[str]) -> bool:
    if head == "#ifdef":
        return rest.strip() in defined
    if head == "#ifndef":
        return rest.strip() not in defined
    expr = re.sub(r"defined\s*\(\s*(\w+)\s*\)", lambda m: str(m.group(1) in defined), rest)
    expr = expr.replace("&&", " and ").replace("||", " or ").replace("!", " not ")
    if not re.fullmatch(r"[\sA-Za-z()]*", expr) or set(re.findall(r"\w+", expr)) - {
            "True", "False", "and", "or", "not"}:
        raise ShaderError(f"a preprocessor condition the translation does not read: {rest!r}")
    return bool(eval(expr, {"__builtins__": {}}))  # only True/False/and/or/not reach here


def _point_size(body: list[str]) -> list[str]:
    for k in range(len(body) - 1, -1, -1):
        if body[k].strip() == "}":
            return body[:k] + ["    gl_PointSize = u_point_size;"] + body[k:]
    raise ShaderError(f"{LINES_VERTEX}: no closing brace of main")


def features(name: str) -> tuple[str, ...]:
    """The feature names ``glsl120/name`` tests (``#ifdef``, ``#ifndef``, ``defined()``)."""
    return tuple(sorted(set(_FEATURE.findall(shader_source(name)))))


@lru_cache(maxsize=None)
def program(style: str, defines: tuple[str, ...]) -> dict[str, str]:
    """{"vertex", "fragment"} GLSL ES sources of a surface program (native defines)."""
    return {"vertex": translate(VERTEX_SHADER, defines),
            "fragment": translate(FRAGMENT_SHADER[style], defines)}


@lru_cache(maxsize=None)
def line_program(orthographic: bool) -> dict[str, str]:
    defines = ("ORTHOGRAPHIC",) if orthographic else ()
    return {"vertex": translate(LINES_VERTEX, defines),
            "fragment": translate(LINES_FRAGMENT, defines)}


def every_variant() -> list[dict[str, str]]:
    """Programs that together hold every shader text the page can be asked for: each
    drawn style with every feature combination ``shader_defines`` can give (a feature a
    file never tests makes no new text), each vertex and each fragment text in at
    least one program, and both line programs.  The browser test compiles and links
    each."""
    from ..render.styles import HITS, shader_defines
    from ..render.tone import Tone

    programs: list[dict[str, str]] = []
    vertices: set[str] = set()
    fragments: set[str] = set()
    tones = (None, Tone(ao=0.5), Tone(depth=0.5), Tone(ao=0.5, depth=0.5))
    for style in STYLES:
        for flags in itertools.product((False, True), repeat=5):
            specular, two_sided, ortho, blend, round_dots = flags
            for hit, tone in itertools.product(HITS, tones):
                defines = shader_defines(style, specular=specular, two_sided=two_sided,
                                         orthographic=ortho, blend=blend, hit=hit, tone=tone,
                                         round_dots=round_dots)
                v = _relevant(VERTEX_SHADER, defines)
                f = FRAGMENT_SHADER[style] + ":" + _relevant(FRAGMENT_SHADER[style], defines)
                if v not in vertices or f not in fragments:
                    vertices.add(v)
                    fragments.add(f)
                    programs.append({"name": f"{style}:{','.join(defines)}",
                                     **program(style, defines)})
    for ortho in (False, True):
        programs.append({"name": f"lines:{'ORTHOGRAPHIC' if ortho else ''}",
                         **line_program(ortho)})
    return programs


def _relevant(name: str, defines: tuple[str, ...]) -> str:
    wanted = set(features(name))
    return ",".join(d for d in defines if d in wanted)


def uniform_names(sources: Mapping[str, Any]) -> set[str]:
    """The uniforms a program's texts declare (the page sets these by name)."""
    found: set[str] = set()
    for text in sources.values():
        found |= set(re.findall(r"^\s*uniform\s+\w+\s+(\w+)", text, flags=re.M))
    return found
