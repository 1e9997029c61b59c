#version 120
// Shared vertex stage: per-vertex reflected intensity (diffuse + specular),
// plus the object-space position and normal the multi-cube mapping needs.
// Positions arrive relative to the mesh's anchor; cube_offset in the
// fragment stage restores the global cube grid.
// TWO_SIDED is OpenGL's two-sided model: the side seen from behind is lit
// one-sided with the normal flipped; the fragment stage picks the side
// with gl_FrontFacing.

uniform vec3 light_direction;   // eye space, towards the light
uniform float ambient;
uniform float diffuse;
#ifdef SPECULAR
uniform float specular;
uniform float shininess;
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
#ifdef CUBE_MAPPING
    // The surface's own normal on both sides: the dots stay attached to
    // the surface when it turns its back to the viewer.
    v_position = gl_Vertex.xyz;
    v_normal = gl_Normal;
#endif
}
