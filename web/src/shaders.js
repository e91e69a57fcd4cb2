// The surface shaders of every layer. They compute what src/render/picture.cpp computes per pixel,
// with the constants the page's settings carry from src/render/colormap.h (lighting, colours,
// colour look-up tables), so a layer looks as the PNG picture of the same property does:
// - lit colours: colour x min(1, ambient + diffuse (n.l) + specular (n.h)^shininess), the light a
//   headlight above and left of the eye;
// - reflection lines: g = sin(stripes x phi), phi the angle of the reflected view vector about the
//   lights' direction, measured from the reflection straight back at the viewer; anti-aliased by
//   g / |grad g| (reflection_field() in reflection.cpp, stripe_colour() in picture.cpp).
// Normals are turned toward the viewer, as the pictures' frames turn them. The camera is
// orthographic, so the view vector is +z in view space at every pixel.

export const vertexShader = /* glsl */ `
precision highp float;
#ifdef MOVED
in vec3 a_offset;  // a morph target's position delta: the layer's shape moves the geometry's
#endif
#ifdef VALUES
in float a_value;
out float v_value;
#endif
#ifdef REGIONS
in float a_region;
flat out float v_region;
#endif
uniform float u_point_size;
out vec3 v_normal;

void main() {
  v_normal = normalMatrix * normal;
#ifdef VALUES
  v_value = a_value;
#endif
#ifdef REGIONS
  v_region = a_region;
#endif
  vec3 p = position;
#ifdef MOVED
  p += a_offset;
#endif
  gl_Position = projectionMatrix * modelViewMatrix * vec4(p, 1.0);
#ifdef POINTS
  gl_PointSize = u_point_size;
#endif
}
`;

export const fragmentShader = /* glsl */ `
precision highp float;
#ifdef VALUES
in float v_value;
uniform sampler2D u_lut;
uniform vec2 u_quantized;  // the value at 0 and at 1 of the normalized attribute
uniform vec2 u_domain;     // the values at the first and the last texel's edge of the table
#endif
#ifdef REGIONS
flat in float v_region;
uniform sampler2D u_palette;  // region id + 1 -> colour, 256 texels a row; texel 0 unassigned
#endif
in vec3 v_normal;
uniform vec3 u_base;           // a plain layer's colour
uniform vec4 u_lighting;       // ambient, diffuse, specular, shininess
uniform vec3 u_light;          // toward the light, view space
uniform vec3 u_half;           // half vector of light and eye
uniform bool u_reflection;
uniform vec3 u_along;          // the lights' direction, view space
uniform float u_stripes;       // periods per turn
uniform vec2 u_stripe_greys;   // dark and lit stripe, 0..1
out vec4 colour;

vec3 base_colour() {
#if defined(VALUES)
  float value = mix(u_quantized.x, u_quantized.y, v_value);
  float t = clamp((value - u_domain.x) / (u_domain.y - u_domain.x), 0.0, 1.0);
  int size = textureSize(u_lut, 0).x;
  return texelFetch(u_lut, ivec2(min(int(t * float(size)), size - 1), 0), 0).rgb;
#elif defined(REGIONS)
  int id = int(v_region * 65535.0 + 0.5);
  return texelFetch(u_palette, ivec2(id % 256, id / 256), 0).rgb;
#else
  return u_base;
#endif
}

float stripe(vec3 n) {
  const vec3 eye = vec3(0.0, 0.0, 1.0);
  vec3 s = eye - dot(eye, u_along) * u_along;
  s = length(s) < 1e-6 ? normalize(cross(u_along, abs(u_along.x) < 0.9 ? vec3(1, 0, 0) : vec3(0, 1, 0))) : normalize(s);
  vec3 t = cross(u_along, s);
  vec3 r = 2.0 * dot(n, eye) * n - eye;
  float g = sin(u_stripes * atan(dot(r, t), dot(r, s)));
  float gradient = length(vec2(dFdx(g), dFdy(g)));
  float lit = gradient > 1e-6 ? clamp(0.5 + g / gradient, 0.0, 1.0) : step(0.0, g);
  return mix(u_stripe_greys.x, u_stripe_greys.y, lit);
}

void main() {
  vec3 n = normalize(v_normal);
#ifdef POINTS
  // A disc in the plane of its normal seen face-on is a circle; tilted, an ellipse whose short axis
  // lies along the normal's screen direction, |n.z| of the radius (floored so edge-on discs stay seen).
  vec2 p = vec2(2.0 * gl_PointCoord.x - 1.0, 1.0 - 2.0 * gl_PointCoord.y);
  vec2 across = length(n.xy) > 1e-4 ? normalize(n.xy) : vec2(1.0, 0.0);
  float a = dot(p, across) / max(abs(n.z), 0.25), b = dot(p, vec2(-across.y, across.x));
  if (a * a + b * b > 1.0) discard;
#endif
  if (n.z < 0.0) n = -n;
  if (u_reflection) {
    colour = vec4(vec3(stripe(n)), 1.0);
    return;
  }
  float lambert = max(0.0, dot(n, u_light));
  float highlight = pow(max(0.0, dot(n, u_half)), u_lighting.w);
  float brightness = min(1.0, u_lighting.x + u_lighting.y * lambert + u_lighting.z * highlight);
  colour = vec4(min(base_colour() * brightness, vec3(1.0)), 1.0);
}
`;
