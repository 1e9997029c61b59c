#version 120
// Measurement pass: writes the varyings the stipple stage reads into two
// float targets, so the NumPy twin can recompute every pixel.

uniform float attribute_id;     // render.frame.actor_id of the actor; 0 stays "no surface"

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

void main()
{
    gl_FragData[0] = vec4(v_position, SURFACE_INTENSITY);
    gl_FragData[1] = vec4(v_normal, attribute_id);
}
