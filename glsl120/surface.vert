#version 120
// Shared vertex stage: per-vertex reflected intensity (diffuse + specular),
// plus the object-space position and normal the multi-cube mapping needs.
// Positions arrive relative to the mesh's anchor; cube_offset in the
// fragment stage restores the global cube grid.

uniform vec3 light_direction;   // eye space, towards the light
uniform float ambient;
uniform float diffuse;
#ifdef SPECULAR
uniform float specular;
uniform float shininess;
#endif

varying float v_intensity;
#ifdef CUBE_MAPPING
varying vec3 v_position;
varying vec3 v_normal;
#endif

float facing(float cosine)
{
#ifdef TWO_SIDED
    return abs(cosine);
#else
    return max(cosine, 0.0);
#endif
}

void main()
{
    gl_Position = gl_ModelViewProjectionMatrix * gl_Vertex;
    vec3 n = normalize(gl_NormalMatrix * gl_Normal);
    vec3 l = normalize(light_direction);
    float ndl = facing(dot(n, l));
    float intensity = ambient + diffuse * ndl;
#ifdef SPECULAR
#ifdef ORTHOGRAPHIC
    vec3 v = vec3(0.0, 0.0, 1.0);
#else
    vec3 v = -normalize((gl_ModelViewMatrix * gl_Vertex).xyz);
#endif
    float ndh = facing(dot(n, normalize(l + v)));
    if (ndl > 0.0)
        intensity += specular * pow(ndh, shininess);
#endif
    v_intensity = intensity;
#ifdef CUBE_MAPPING
    v_position = gl_Vertex.xyz;
    v_normal = gl_Normal;
#endif
}
