#version 120
// Plain shading: the object's colour scaled by the interpolated intensity
// (the "only shading" mode of the paper's Table 1).

uniform vec4 surface_color;

varying float v_intensity;

void main()
{
    gl_FragColor = vec4(surface_color.rgb * clamp(v_intensity, 0.0, 1.0), surface_color.a);
}
