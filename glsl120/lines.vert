#version 120
// Line pass (silhouettes, creases, suggestive contours): positions relative
// to the mesh's anchor, pulled towards the eye along their view ray by
// depth_bias (eye-space units), so a line lying on its own surface wins the
// depth test there yet stays on the same pixel; lines behind other surfaces
// stay hidden.  The pull stops just behind the near plane, so it never clips.

uniform float depth_bias;
uniform float near_plane;

void main()
{
    vec4 eye = gl_ModelViewMatrix * gl_Vertex;
    float keep = near_plane * 1.001;
#ifdef ORTHOGRAPHIC
    eye.z = min(eye.z + depth_bias, max(eye.z, -keep));
#else
    float distance = length(eye.xyz);
    float pulled = 1.0 - depth_bias / max(distance, 1e-30);
    eye.xyz *= min(max(pulled, keep / max(-eye.z, 1e-30)), 1.0);
#endif
    gl_Position = gl_ProjectionMatrix * eye;
}
