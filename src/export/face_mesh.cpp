#include "export/face_mesh.h"

#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstring>

#include <BRepMesh_IncrementalMesh.hxx>
#include <BRep_Tool.hxx>
#include <Poly_Triangulation.hxx>
#include <TopLoc_Location.hxx>

namespace scanfit::cad {
namespace {

std::optional<FaceMesh> mesh_face(const TopoDS_Face& face, double deflection) {
  const BRepMesh_IncrementalMesh mesher(face, deflection, Standard_False, 0.5);
  TopLoc_Location location;
  const Handle(Poly_Triangulation) tri = BRep_Tool::Triangulation(face, location);
  if (tri.IsNull()) return std::nullopt;
  FaceMesh out;
  for (int i = 1; i <= tri->NbNodes(); ++i) {
    const gp_Pnt p = tri->Node(i).Transformed(location.Transformation());
    out.nodes.emplace_back(p.X(), p.Y(), p.Z());
    if (tri->HasUVNodes()) out.uv.emplace_back(tri->UVNode(i).X(), tri->UVNode(i).Y());
  }
  for (int t = 1; t <= tri->NbTriangles(); ++t) {
    int a = 0, b = 0, c = 0;
    tri->Triangle(t).Get(a, b, c);
    out.triangles.push_back({a - 1, b - 1, c - 1});
  }
  return out;
}

// The child's message: three counts (nodes, uv, triangles; nodes = SIZE_MAX for no triangulation),
// then the arrays as they lie in memory.
std::vector<char> serialize(const std::optional<FaceMesh>& mesh) {
  const std::uint64_t counts[3] = {mesh ? mesh->nodes.size() : UINT64_MAX, mesh ? mesh->uv.size() : 0,
                                   mesh ? mesh->triangles.size() : 0};
  std::vector<char> bytes(reinterpret_cast<const char*>(counts), reinterpret_cast<const char*>(counts + 3));
  if (mesh) {
    const auto append = [&](const auto& values) {
      const char* at = reinterpret_cast<const char*>(values.data());
      bytes.insert(bytes.end(), at, at + values.size() * sizeof(values[0]));
    };
    append(mesh->nodes);
    append(mesh->uv);
    append(mesh->triangles);
  }
  return bytes;
}

std::optional<FaceMesh> deserialize(const std::vector<char>& bytes) {
  std::uint64_t counts[3];
  if (bytes.size() < sizeof counts) return std::nullopt;
  std::memcpy(counts, bytes.data(), sizeof counts);
  if (counts[0] == UINT64_MAX) return std::nullopt;
  FaceMesh mesh;
  const std::size_t expected = sizeof counts + counts[0] * sizeof(Eigen::Vector3d) + counts[1] * sizeof(Eigen::Vector2d) +
                               counts[2] * sizeof(std::array<int, 3>);
  if (counts[0] > bytes.size() || counts[1] > bytes.size() || counts[2] > bytes.size() || bytes.size() != expected)
    return std::nullopt;
  const char* at = bytes.data() + sizeof counts;
  const auto take = [&](auto& values, std::uint64_t count) {
    values.resize(count);
    if (count > 0) std::memcpy(values.data()->data(), at, count * sizeof(values[0]));
    at += count * sizeof(values[0]);
  };
  take(mesh.nodes, counts[0]);
  take(mesh.uv, counts[1]);
  take(mesh.triangles, counts[2]);
  return mesh;
}

bool write_all(int fd, const std::vector<char>& bytes) {
  for (std::size_t done = 0; done < bytes.size();) {
    const ssize_t n = write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace

std::optional<FaceMesh> mesh_face_within(const TopoDS_Face& face, double deflection, double seconds) {
  int fds[2];
  if (pipe(fds) != 0) return mesh_face(face, deflection);
  const pid_t child = fork();
  if (child < 0) {
    close(fds[0]);
    close(fds[1]);
    return mesh_face(face, deflection);
  }
  if (child == 0) {
    // Only this thread exists here; _exit skips the parent's exit handlers and stdio buffers.
    close(fds[0]);
    _exit(write_all(fds[1], serialize(mesh_face(face, deflection))) ? 0 : 1);
  }
  close(fds[1]);
  using Clock = std::chrono::steady_clock;
  const Clock::time_point deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
  std::vector<char> bytes;
  bool complete = false;
  char buffer[1 << 16];
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
    if (left <= 0) break;
    pollfd ready{fds[0], POLLIN, 0};
    const int polled = poll(&ready, 1, static_cast<int>(std::min<long long>(left, 1 << 30)));
    if (polled < 0 && errno == EINTR) continue;
    if (polled <= 0) break;
    const ssize_t n = read(fds[0], buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      complete = n == 0;
      break;
    }
    bytes.insert(bytes.end(), buffer, buffer + n);
  }
  if (!complete) kill(child, SIGKILL);
  close(fds[0]);
  int status = 0;
  while (waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
  if (!complete || !WIFEXITED(status) || WEXITSTATUS(status) != 0) return std::nullopt;
  return deserialize(bytes);
}

}  // namespace scanfit::cad
