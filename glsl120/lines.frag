#version 120
// Line pass: one flat colour per structure.

uniform vec4 line_color;

void main()
{
    gl_FragColor = line_color;
}
