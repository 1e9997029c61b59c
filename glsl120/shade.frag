#version 120
// Plain shading: the object's colour scaled by the interpolated intensity
// (the "only shading" mode of the paper's Table 1).

uniform vec4 surface_color;

varying float v_intensity;
#ifdef TWO_SIDED
// the side the viewer sees: the back one is lit with its normal flipped
varying float v_back_intensity;
#define SURFACE_INTENSITY (gl_FrontFacing ? v_intensity : v_back_intensity)
#else
#define SURFACE_INTENSITY v_intensity
#endif

void main()
{
    gl_FragColor = vec4(surface_color.rgb * clamp(SURFACE_INTENSITY, 0.0, 1.0), surface_color.a);
}
