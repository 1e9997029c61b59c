#version 120
// Multi-cube mapping (Baer et al., section 4.1): the position is folded into
// one reference cube, the normal's major axis picks the cube side, and the
// line from the folded position along the normal meets that side at the
// texel that decides black dot or paper.

uniform sampler2D tone_texture;
uniform float texture_size;     // texels per side
uniform float cube_size;
uniform vec3 cube_offset;       // mod(anchor, cube_size), computed in float64
uniform float min_intensity;    // keeps grey-0 texels white on dark surfaces
uniform float tone_tolerance;   // half a grey step: values at a tone step never sparkle
#ifdef LEVEL_BLEND
uniform float blend_cube_size;
uniform vec3 blend_cube_offset;
uniform float blend_weight;
#endif
#ifdef COLOR
uniform vec4 paper_color;       // object colour and opacity
#else
uniform float paper_opacity;    // white paper
#endif
uniform float dot_opacity;
#ifdef DOT_DECISION
uniform float attribute_id;     // render.frame.actor_id of the actor, as in attributes.frag
#endif

varying float v_intensity;
#ifdef TWO_SIDED
// the side the viewer sees: the back one is lit with its normal flipped
varying float v_back_intensity;
#define SURFACE_INTENSITY (gl_FrontFacing ? v_intensity : v_back_intensity)
#else
#define SURFACE_INTENSITY v_intensity
#endif
varying vec3 v_position;
varying vec3 v_normal;

const float MIN_AXIS = 1e-6;
// Ties between normal components go to x, then y, within this margin, so
// float noise on a 45-degree surface cannot flip the side pixel by pixel.
const float TIE_MARGIN = 1e-4;
#ifdef ROUND_DOTS
// Disc radius squared, in texels: area one texel, the ink of a square dot
// (cube_mapping.DOT_RADIUS_SQUARED, exact in float32).
const float DOT_RADIUS_SQUARED = 1306.0 / 4096.0;
#endif

float grey_at(vec2 texel)
{
    return texture2D(tone_texture, (texel + 0.5) / texture_size).r;
}

// 1.0 where the texel (square dots) or a dot's disc (round dots) covers the fragment.
float texel_dark(float size, vec3 offset, float reach)
{
    vec3 q = v_position + offset;
    vec3 pc = q - size * floor(q / size);
    vec3 n = v_normal;
    vec3 a = abs(n);
    float nk;
    float pk;
    vec2 po;
    vec2 no;
    if (a.x >= a.y - TIE_MARGIN && a.x >= a.z - TIE_MARGIN) {
        nk = n.x; pk = pc.x; po = pc.yz; no = n.yz;
    } else if (a.y >= a.z - TIE_MARGIN) {
        nk = n.y; pk = pc.y; po = pc.xz; no = n.xz;
    } else {
        nk = n.z; pk = pc.z; po = pc.xy; no = n.xy;
    }
    float plane = nk > 0.0 ? size : 0.0;
    float t = abs(nk) >= MIN_AXIS ? (plane - pk) / nk : 0.0;
#if defined(HIT_WRAP) || defined(HIT_BISECTOR)
    // The tone texture tiles seamlessly, so a hit beyond the side wraps into it.
#ifdef HIT_BISECTOR
    // Along the bisector of n and the side's axis: a tilted plane lands unstretched.
    vec2 hit = po + (abs(nk) / (1.0 + abs(nk))) * t * no;
#else
    vec2 hit = po + t * no;
#endif
    vec2 uv = (hit - size * floor(hit / size)) / size;
#else
    vec2 uv = clamp(po + t * no, 0.0, size) / size;
#endif
    vec2 cell = uv * texture_size;
    vec2 texel = min(floor(cell), texture_size - 1.0);
#ifdef ROUND_DOTS
    // A disc of one texel's area about each dark texel's centre: it reaches
    // into this texel only from the neighbours across the nearer edges.
    vec2 d = cell - texel - 0.5;
    vec2 step_to = vec2(d.x >= 0.0 ? 1.0 : -1.0, d.y >= 0.0 ? 1.0 : -1.0);
    vec2 du = d - vec2(step_to.x, 0.0);
    vec2 dv = d - vec2(0.0, step_to.y);
    // the texture tiles seamlessly: a neighbour past its edge wraps
    vec2 next = mod(texel + step_to, texture_size);
    float dark = 0.0;
    if (dot(d, d) <= DOT_RADIUS_SQUARED)
        dark = step(reach, grey_at(texel));
    if (dot(du, du) <= DOT_RADIUS_SQUARED)
        dark = max(dark, step(reach, grey_at(vec2(next.x, texel.y))));
    if (dot(dv, dv) <= DOT_RADIUS_SQUARED)
        dark = max(dark, step(reach, grey_at(vec2(texel.x, next.y))));
    return dark;
#else
    return step(reach, grey_at(texel));
#endif
}

void main()
{
    float intensity = clamp(SURFACE_INTENSITY, min_intensity, 1.0);
    float reach = intensity - tone_tolerance;
    float dark = texel_dark(cube_size, cube_offset, reach);
#ifdef DOT_DECISION
    // The vector export's pass: attributes.frag's targets, and whether each
    // level's texel is dark in the id's fraction (1/4 this level, 1/2 the
    // blended one), each level on its own: a level's dots fade, not mix.
    float flags = 0.25 * dark;
#ifdef LEVEL_BLEND
    flags += 0.5 * texel_dark(blend_cube_size, blend_cube_offset, reach);
#endif
    gl_FragData[0] = vec4(v_position, SURFACE_INTENSITY);
    gl_FragData[1] = vec4(v_normal, attribute_id + flags);
#else
#ifdef LEVEL_BLEND
    float other = texel_dark(blend_cube_size, blend_cube_offset, reach);
    dark = mix(dark, other, blend_weight);
#endif
#ifdef COLOR
    vec4 paper = paper_color;
#else
    vec4 paper = vec4(1.0, 1.0, 1.0, paper_opacity);
#endif
    vec4 ink = vec4(0.0, 0.0, 0.0, dot_opacity);
    vec4 color = mix(paper, ink, dark);
    if (color.a <= 0.0)
        discard;
    gl_FragColor = color;
#endif
}
