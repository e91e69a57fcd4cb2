#include "scanfit/render/frame.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/osmesa.h>
#include <GL/gl.h>
#include <GL/glext.h>

#include <dlfcn.h>

#include <algorithm>
#include <limits>
#include <mutex>
#include <string>

#include "scanfit/core/errors.h"
#include "scanfit/core/parallel.h"

namespace scanfit {
namespace {

// Vertices arrive in pixel coordinates with depth in [0, 1] (0 nearest), computed in double on the
// CPU, so the shader only maps them to clip space and float precision is spent on pixels, not on
// world coordinates far from the origin.
constexpr const char* k_vertex_shader = R"(#version 330 core
layout(location = 0) in vec3 a_screen;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in float a_scalar;
layout(location = 3) in int a_region;
layout(location = 4) in vec2 a_disc;
uniform vec2 u_size;
out vec3 v_normal;
out float v_scalar;
out vec2 v_disc;
flat out int v_region;
void main() {
  gl_Position = vec4(2.0 * a_screen.x / u_size.x - 1.0, 1.0 - 2.0 * a_screen.y / u_size.y, 2.0 * a_screen.z - 1.0, 1.0);
  v_normal = a_normal;
  v_scalar = a_scalar;
  v_disc = a_disc;
  v_region = a_region;
}
)";

constexpr const char* k_fragment_shader = R"(#version 330 core
in vec3 v_normal;
in float v_scalar;
in vec2 v_disc;
flat in int v_region;
layout(location = 0) out vec4 o_normal;
layout(location = 1) out vec4 o_value;
void main() {
  if (dot(v_disc, v_disc) > 1.0) discard;
  o_normal = vec4(v_normal, 1.0);
  o_value = vec4(v_scalar, float(v_region), gl_FragCoord.z, 1.0);
}
)";

// Mesa is loaded when the first picture is drawn, not at start: libOSMesa pulls in LLVM, and
// mapping and relocating it costs every other command about 45 MB of resident memory and 0.1 s.
// The GL functions come from OSMesaGetProcAddress; their types from the prototypes of gl.h and
// glext.h, which are declared but never linked.
#define SCANFIT_GL_FUNCTIONS(X) X(AttachShader) X(BindBuffer) X(BindFramebuffer) X(BindRenderbuffer) \
  X(BindVertexArray) X(BufferData) X(CheckFramebufferStatus) X(Clear) X(ClearColor) X(ClearDepth) X(CompileShader) \
  X(CreateProgram) X(CreateShader) X(DeleteBuffers) X(DeleteFramebuffers) X(DeleteProgram) X(DeleteRenderbuffers) \
  X(DeleteShader) X(DeleteVertexArrays) X(DepthFunc) X(DrawBuffers) X(DrawElements) X(Enable) \
  X(EnableVertexAttribArray) X(FramebufferRenderbuffer) X(GenBuffers) X(GenFramebuffers) X(GenRenderbuffers) \
  X(GenVertexArrays) X(GetError) X(GetProgramiv) X(GetShaderInfoLog) X(GetShaderiv) X(GetUniformLocation) \
  X(LinkProgram) X(PixelStorei) X(ProvokingVertex) X(ReadBuffer) X(ReadPixels) X(RenderbufferStorage) \
  X(ShaderSource) X(Uniform2f) X(UseProgram) X(VertexAttrib2f) X(VertexAttribIPointer) X(VertexAttribPointer) \
  X(Viewport)

struct OsMesa {
  decltype(&::OSMesaCreateContextAttribs) CreateContextAttribs = nullptr;
  decltype(&::OSMesaMakeCurrent) MakeCurrent = nullptr;
  decltype(&::OSMesaDestroyContext) DestroyContext = nullptr;
#define SCANFIT_GL_POINTER(name) decltype(&::gl##name) name = nullptr;
  SCANFIT_GL_FUNCTIONS(SCANFIT_GL_POINTER)
#undef SCANFIT_GL_POINTER
};

// The library once per process; throws when Mesa is absent or lacks a function.
const OsMesa& load_osmesa() {
  static const OsMesa api = [] {
    void* library = nullptr;
    for (const char* name : {"libOSMesa.so.8", "libOSMesa.so"})
      if ((library = dlopen(name, RTLD_NOW | RTLD_LOCAL))) break;
    if (!library) throw Error("render: cannot load libOSMesa.so.8 (Debian package libosmesa6): " + std::string(dlerror()));
    const auto symbol = [&](const char* name) {
      void* address = dlsym(library, name);
      if (!address) throw Error(std::string("render: libOSMesa lacks ") + name);
      return address;
    };
    OsMesa out;
    out.CreateContextAttribs = reinterpret_cast<decltype(out.CreateContextAttribs)>(symbol("OSMesaCreateContextAttribs"));
    out.MakeCurrent = reinterpret_cast<decltype(out.MakeCurrent)>(symbol("OSMesaMakeCurrent"));
    out.DestroyContext = reinterpret_cast<decltype(out.DestroyContext)>(symbol("OSMesaDestroyContext"));
    const auto proc = reinterpret_cast<decltype(&::OSMesaGetProcAddress)>(symbol("OSMesaGetProcAddress"));
    const auto gl_function = [&](const char* name) {
      const OSMESAproc address = proc(name);
      if (!address) throw Error(std::string("render: OSMesa has no ") + name);
      return address;
    };
#define SCANFIT_GL_LOAD(name) out.name = reinterpret_cast<decltype(out.name)>(gl_function("gl" #name));
    SCANFIT_GL_FUNCTIONS(SCANFIT_GL_LOAD)
#undef SCANFIT_GL_LOAD
    return out;
  }();
  return api;
}

// Set under gl_mutex() by the Context that makes a context current.
const OsMesa* gl = nullptr;

// OSMesa keeps one current context per thread; rendering is serialised so that concurrent callers
// (tests, a future GUI-less server) never share one.
std::mutex& gl_mutex() {
  static std::mutex mutex;
  return mutex;
}

class Context {
 public:
  Context(int width, int height) : buffer_(static_cast<std::size_t>(width) * height * 4) {
    const int attributes[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24, OSMESA_STENCIL_BITS, 0,
                              OSMESA_PROFILE, OSMESA_CORE_PROFILE, OSMESA_CONTEXT_MAJOR_VERSION, 3,
                              OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
    gl = &load_osmesa();
    context_ = gl->CreateContextAttribs(attributes, nullptr);
    if (!context_) throw Error("render: cannot create an OSMesa OpenGL 3.3 context");
    if (!gl->MakeCurrent(context_, buffer_.data(), GL_UNSIGNED_BYTE, width, height)) {
      gl->DestroyContext(context_);
      throw Error("render: cannot make the OSMesa context current");
    }
  }
  ~Context() {
    gl->MakeCurrent(nullptr, nullptr, GL_UNSIGNED_BYTE, 0, 0);
    gl->DestroyContext(context_);
  }
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

 private:
  std::vector<unsigned char> buffer_;
  OSMesaContext context_ = nullptr;
};

GLuint compile(GLenum kind, const char* source) {
  const GLuint shader = gl->CreateShader(kind);
  gl->ShaderSource(shader, 1, &source, nullptr);
  gl->CompileShader(shader);
  GLint ok = 0;
  gl->GetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[1024] = {};
    gl->GetShaderInfoLog(shader, sizeof log, nullptr, log);
    gl->DeleteShader(shader);
    throw Error(std::string("render: shader does not compile: ") + log);
  }
  return shader;
}

GLuint link_program() {
  const GLuint vertex = compile(GL_VERTEX_SHADER, k_vertex_shader);
  const GLuint fragment = compile(GL_FRAGMENT_SHADER, k_fragment_shader);
  const GLuint program = gl->CreateProgram();
  gl->AttachShader(program, vertex);
  gl->AttachShader(program, fragment);
  gl->LinkProgram(program);
  gl->DeleteShader(vertex);
  gl->DeleteShader(fragment);
  GLint ok = 0;
  gl->GetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) throw Error("render: shader program does not link");
  return program;
}

// Geometry as the GL sees it: one entry per GL vertex (a mesh vertex, or a splat corner).
struct Batch {
  std::vector<float> screen;  // x, y in pixels, depth in [0, 1]
  std::vector<float> normal;
  std::vector<float> scalar;
  std::vector<std::int32_t> region;
  std::vector<float> disc;    // splat corner in disc coordinates; empty for meshes
  std::vector<std::uint32_t> indices;
};

void put_screen(const Camera& camera, const Eigen::Vector3d& p, float* out) {
  const Eigen::Vector2d s = camera.project(p);
  const double span = std::max(camera.near_depth - camera.far_depth, 1e-30);
  out[0] = static_cast<float>(s.x());
  out[1] = static_cast<float>(s.y());
  // 0 nearest: the margin keeps splat corners that stand out of the model's depth range inside.
  out[2] = static_cast<float>(std::clamp(0.05 + 0.9 * (camera.near_depth - camera.depth(p)) / span, 0.0, 1.0));
}

Batch mesh_batch(const Shape& shape, const Camera& camera, const RasterInputs& inputs) {
  const std::size_t n = shape.size();
  Batch batch;
  batch.screen.resize(3 * n);
  batch.normal.resize(3 * n);
  batch.scalar.assign(n, 0.0f);
  batch.region.assign(n, -1);
  parallel_for(n, [&](std::size_t i) {
    put_screen(camera, shape.positions[i].cast<double>(), &batch.screen[3 * i]);
    for (int c = 0; c < 3; ++c) batch.normal[3 * i + c] = shape.normals[i][c];
  }, 4096);
  if (!inputs.scalar.empty()) std::copy(inputs.scalar.begin(), inputs.scalar.end(), batch.scalar.begin());
  if (!inputs.region.empty()) std::copy(inputs.region.begin(), inputs.region.end(), batch.region.begin());
  batch.indices.resize(3 * shape.triangles.size());
  for (std::size_t t = 0; t < shape.triangles.size(); ++t)
    for (int c = 0; c < 3; ++c) batch.indices[3 * t + c] = shape.triangles[t][c];
  return batch;
}

// A cloud as squares of side 2r in each point's tangent plane; the fragment shader cuts the disc.
Batch splat_batch(const Shape& shape, const Camera& camera, const RasterInputs& inputs) {
  const std::size_t n = shape.size();
  const double r = inputs.splat_radius;
  Batch batch;
  batch.screen.resize(12 * n);
  batch.normal.resize(12 * n);
  batch.scalar.assign(4 * n, 0.0f);
  batch.region.assign(4 * n, -1);
  batch.disc.resize(8 * n);
  batch.indices.resize(6 * n);
  constexpr double corners[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
  parallel_for(n, [&](std::size_t i) {
    const Eigen::Vector3d p = shape.positions[i].cast<double>();
    Eigen::Vector3d normal = shape.normals[i].cast<double>();
    if (normal.squaredNorm() < 1e-12) normal = camera.eye;  // unknown orientation: face the viewer
    normal.normalize();
    const Eigen::Vector3d helper = std::abs(normal.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    const Eigen::Vector3d t1 = normal.cross(helper).normalized();
    const Eigen::Vector3d t2 = normal.cross(t1);
    for (int c = 0; c < 4; ++c) {
      const std::size_t v = 4 * i + c;
      put_screen(camera, p + r * (corners[c][0] * t1 + corners[c][1] * t2), &batch.screen[3 * v]);
      for (int k = 0; k < 3; ++k) batch.normal[3 * v + k] = static_cast<float>(normal[k]);
      batch.disc[2 * v] = static_cast<float>(corners[c][0]);
      batch.disc[2 * v + 1] = static_cast<float>(corners[c][1]);
      if (!inputs.scalar.empty()) batch.scalar[v] = inputs.scalar[i];
      if (!inputs.region.empty()) batch.region[v] = inputs.region[i];
    }
    const std::uint32_t base = static_cast<std::uint32_t>(4 * i);
    const std::uint32_t quad[6] = {base, base + 1, base + 2, base, base + 2, base + 3};
    std::copy(quad, quad + 6, &batch.indices[6 * i]);
  }, 4096);
  return batch;
}

template <class T>
GLuint upload(GLenum target, const std::vector<T>& values) {
  GLuint buffer = 0;
  gl->GenBuffers(1, &buffer);
  gl->BindBuffer(target, buffer);
  gl->BufferData(target, static_cast<GLsizeiptr>(values.size() * sizeof(T)), values.data(), GL_STATIC_DRAW);
  return buffer;
}

// The two float colour targets (normal; scalar, region, depth) and the depth buffer drawn into.
struct Targets {
  GLuint framebuffer = 0, colour[2] = {}, depth = 0;
};

Targets make_targets(int width, int height) {
  Targets t;
  gl->GenFramebuffers(1, &t.framebuffer);
  gl->BindFramebuffer(GL_FRAMEBUFFER, t.framebuffer);
  gl->GenRenderbuffers(2, t.colour);
  for (int k = 0; k < 2; ++k) {
    gl->BindRenderbuffer(GL_RENDERBUFFER, t.colour[k]);
    gl->RenderbufferStorage(GL_RENDERBUFFER, GL_RGBA32F, width, height);
    gl->FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0 + k, GL_RENDERBUFFER, t.colour[k]);
  }
  gl->GenRenderbuffers(1, &t.depth);
  gl->BindRenderbuffer(GL_RENDERBUFFER, t.depth);
  gl->RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, width, height);
  gl->FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, t.depth);
  if (gl->CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw Error("render: float framebuffer unsupported by this OpenGL");
  return t;
}

// Draws `batch` into float targets of width x height and reads them back (RGBA per pixel, GL's
// bottom-up rows) into `normals` and `values`.
void draw_batch(const Batch& batch, int width, int height, std::vector<float>& normals, std::vector<float>& values) {
  std::lock_guard lock(gl_mutex());
  Context context(width, height);
  const GLuint program = link_program();
  gl->UseProgram(program);
  gl->Uniform2f(gl->GetUniformLocation(program, "u_size"), static_cast<float>(width), static_cast<float>(height));

  const Targets targets = make_targets(width, height);
  const GLenum draw[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
  gl->DrawBuffers(2, draw);
  gl->Viewport(0, 0, width, height);
  gl->ClearColor(0, 0, 0, 0);
  gl->ClearDepth(1.0);
  gl->Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  gl->Enable(GL_DEPTH_TEST);
  gl->DepthFunc(GL_LESS);
  gl->ProvokingVertex(GL_FIRST_VERTEX_CONVENTION);  // a triangle takes the region of its first corner

  GLuint vao = 0;
  gl->GenVertexArrays(1, &vao);
  gl->BindVertexArray(vao);
  std::vector<GLuint> buffers;
  auto attribute = [&](GLuint location, const std::vector<float>& data, int components) {
    buffers.push_back(upload(GL_ARRAY_BUFFER, data));
    gl->EnableVertexAttribArray(location);
    gl->VertexAttribPointer(location, components, GL_FLOAT, GL_FALSE, 0, nullptr);
  };
  attribute(0, batch.screen, 3);
  attribute(1, batch.normal, 3);
  attribute(2, batch.scalar, 1);
  buffers.push_back(upload(GL_ARRAY_BUFFER, batch.region));
  gl->EnableVertexAttribArray(3);
  gl->VertexAttribIPointer(3, 1, GL_INT, 0, nullptr);
  if (batch.disc.empty()) {
    gl->VertexAttrib2f(4, 0.0f, 0.0f);
  } else {
    attribute(4, batch.disc, 2);
  }
  buffers.push_back(upload(GL_ELEMENT_ARRAY_BUFFER, batch.indices));
  gl->DrawElements(GL_TRIANGLES, static_cast<GLsizei>(batch.indices.size()), GL_UNSIGNED_INT, nullptr);

  gl->PixelStorei(GL_PACK_ALIGNMENT, 1);
  gl->ReadBuffer(GL_COLOR_ATTACHMENT0);
  gl->ReadPixels(0, 0, width, height, GL_RGBA, GL_FLOAT, normals.data());
  gl->ReadBuffer(GL_COLOR_ATTACHMENT1);
  gl->ReadPixels(0, 0, width, height, GL_RGBA, GL_FLOAT, values.data());
  const GLenum error = gl->GetError();

  gl->DeleteBuffers(static_cast<GLsizei>(buffers.size()), buffers.data());
  gl->DeleteVertexArrays(1, &vao);
  gl->DeleteRenderbuffers(2, targets.colour);
  gl->DeleteRenderbuffers(1, &targets.depth);
  gl->DeleteFramebuffers(1, &targets.framebuffer);
  gl->DeleteProgram(program);
  if (error != GL_NO_ERROR) throw Error("render: OpenGL error " + std::to_string(error));
}

// The frame of the pixels read back: covered pixels get their unit normal (turned to the eye),
// scalar, region and depth; rows top-down like the picture's.
Frame frame_of(const Camera& camera, const std::vector<float>& normals, const std::vector<float>& values) {
  const int width = camera.width, height = camera.height;
  Frame frame;
  frame.width = width;
  frame.height = height;
  const std::size_t pixels = static_cast<std::size_t>(width) * height;
  frame.covered.assign(pixels, 0);
  frame.normal.assign(pixels, Eigen::Vector3f::Zero());
  frame.scalar.assign(pixels, 0.0f);
  frame.region.assign(pixels, -1);
  frame.depth.assign(pixels, static_cast<float>(camera.far_depth));
  frame.scale = camera.scale;
  const double span = camera.near_depth - camera.far_depth;
  const Eigen::Vector3f eye = camera.eye.cast<float>();
  // GL rows run bottom-up; the frame's run top-down like the picture's.
  parallel_for(static_cast<std::size_t>(height), [&](std::size_t row) {
    const std::size_t gl_row = static_cast<std::size_t>(height) - 1 - row;
    for (int x = 0; x < width; ++x) {
      const std::size_t source = (gl_row * width + x) * 4;
      const std::size_t target = row * width + x;
      if (normals[source + 3] <= 0.0f) continue;
      Eigen::Vector3f normal(normals[source], normals[source + 1], normals[source + 2]);
      const float length = normal.norm();
      normal = length > 0 ? Eigen::Vector3f(normal / length) : eye;
      if (normal.dot(eye) < 0) normal = -normal;  // seen from behind: shade the side we see
      frame.covered[target] = 1;
      frame.normal[target] = normal;
      frame.scalar[target] = values[source];
      frame.region[target] = static_cast<std::int32_t>(values[source + 1]);
      frame.depth[target] = static_cast<float>(camera.near_depth - (values[source + 2] - 0.05) / 0.9 * span);  // put_screen inverted
    }
  }, 16);
  return frame;
}

}  // namespace

Frame rasterize(const Shape& shape, const Camera& camera, const RasterInputs& inputs) {
  const std::size_t n = shape.size();
  if (shape.normals.size() != n) throw InputError("rasterize: the shape needs one normal per vertex");
  if (!inputs.scalar.empty() && inputs.scalar.size() != n) throw InputError("rasterize: one scalar per vertex expected");
  if (!inputs.region.empty() && inputs.region.size() != n) throw InputError("rasterize: one region per vertex expected");
  if (!shape.is_mesh() && n > 0 && !(inputs.splat_radius > 0))
    throw InputError::parameter("rasterize", "splat_radius", "> 0 for a point cloud", inputs.splat_radius);
  if (4 * n > std::numeric_limits<std::uint32_t>::max()) throw InputError("rasterize: too many points");

  const int width = camera.width, height = camera.height;
  const Batch batch = shape.is_mesh() ? mesh_batch(shape, camera, inputs) : splat_batch(shape, camera, inputs);

  std::vector<float> normals(static_cast<std::size_t>(width) * height * 4);
  std::vector<float> values(normals.size());
  draw_batch(batch, width, height, normals, values);
  return frame_of(camera, normals, values);
}

}  // namespace scanfit
