#version 120
// Shared vertex stage: per-vertex reflected intensity (diffuse + specular),
// plus the object-space position and normal the multi-cube mapping needs.
// Positions arrive relative to the mesh's anchor; cube_offset in the
// fragment stage restores the global cube grid.
// TWO_SIDED is OpenGL's two-sided model: the side seen from behind is lit
// one-sided with the normal flipped; the fragment stage picks the side
// with gl_FrontFacing.
// TONE_SHAPE and DEPTH_CUE fold tone from shape into both intensities
// (render/tone.py has the formula and its float64 twin): tone_shape is the
// per-vertex factor (1 - ao * occlusion) * (1 + curvature * c); depth
// cueing lightens towards the paper across the scene's depth range.

uniform vec3 light_direction;   // eye space, towards the light
uniform float ambient;
uniform float diffuse;
#ifdef SPECULAR
uniform float specular;
uniform float shininess;
#endif

#ifdef TONE_SHAPE
attribute float tone_shape;
#endif
#ifdef DEPTH_CUE
uniform float depth_near;       // eye-space distance of the scene's nearest corner
uniform float depth_scale;      // 1 / (farthest - nearest)
uniform float depth_weight;
#endif

varying float v_intensity;
#ifdef TWO_SIDED
varying float v_back_intensity;
#endif
#ifdef CUBE_MAPPING
varying vec3 v_position;
varying vec3 v_normal;
#endif

float reflected(vec3 n, vec3 l, vec3 v)
{
    float ndl = max(dot(n, l), 0.0);
    float intensity = ambient + diffuse * ndl;
#ifdef SPECULAR
    if (ndl > 0.0)
        intensity += specular * pow(max(dot(n, normalize(l + v)), 0.0), shininess);
#endif
    return intensity;
}

void main()
{
    gl_Position = gl_ModelViewProjectionMatrix * gl_Vertex;
    vec3 n = normalize(gl_NormalMatrix * gl_Normal);
    vec3 l = normalize(light_direction);
#if defined(SPECULAR) && !defined(ORTHOGRAPHIC)
    vec3 v = -normalize((gl_ModelViewMatrix * gl_Vertex).xyz);
#else
    vec3 v = vec3(0.0, 0.0, 1.0);
#endif
    v_intensity = reflected(n, l, v);
#ifdef TWO_SIDED
    v_back_intensity = reflected(-n, l, v);
#endif
#ifdef TONE_SHAPE
    v_intensity *= tone_shape;
#ifdef TWO_SIDED
    v_back_intensity *= tone_shape;
#endif
#endif
#ifdef DEPTH_CUE
    float depth = -(gl_ModelViewMatrix * gl_Vertex).z;
    float fade = depth_weight * clamp((depth - depth_near) * depth_scale, 0.0, 1.0);
    v_intensity += fade * (1.0 - v_intensity);
#ifdef TWO_SIDED
    v_back_intensity += fade * (1.0 - v_back_intensity);
#endif
#endif
#ifdef CUBE_MAPPING
    // The surface's own normal on both sides: the dots stay attached to
    // the surface when it turns its back to the viewer.
    v_position = gl_Vertex.xyz;
    v_normal = gl_Normal;
#endif
}
