#version 120
// Line pass (silhouettes, creases, suggestive contours): positions relative
// to the mesh's anchor, pulled towards the eye along their view ray by
// depth_bias (eye-space units), so a line lying on its own surface wins the
// depth test there yet stays on the same pixel; lines behind other surfaces
// stay hidden.

uniform float depth_bias;

void main()
{
    vec4 eye = gl_ModelViewMatrix * gl_Vertex;
#ifdef ORTHOGRAPHIC
    eye.z += depth_bias;
#else
    float distance = length(eye.xyz);
    eye.xyz *= max(1.0 - depth_bias / max(distance, 1e-30), 0.01);
#endif
    gl_Position = gl_ProjectionMatrix * eye;
}
