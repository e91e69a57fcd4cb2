#include "scanfit/io/write.h"

#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <functional>
#include <system_error>

#include "io/readers.h"
#include "scanfit/core/errors.h"

namespace scanfit {
namespace {

// Writes what `produce` hands its sink through replace_file().
void write_atomically(const std::filesystem::path& path, const std::function<void(const io::Sink&)>& produce) {
  const std::string name = path.string();
  replace_file(path, [&](const std::filesystem::path& temporary) {
    std::FILE* file = std::fopen(temporary.c_str(), "wb");
    if (!file) throw InputError::at(name, "", std::string("cannot write: ") + std::strerror(errno));
    bool written = true;
    int write_errno = 0;
    const io::Sink sink = [&](std::string_view bytes) {
      if (written && std::fwrite(bytes.data(), 1, bytes.size(), file) != bytes.size()) {
        written = false;
        write_errno = errno;
      }
    };
    try {
      produce(sink);
    } catch (...) {
      std::fclose(file);
      throw;
    }
    const bool closed = std::fclose(file) == 0;
    if (!written || !closed)
      throw InputError::at(name, "", std::string("cannot write: ") + std::strerror(written ? errno : write_errno));
  });
}

// The encoders index arrays by these sizes, so a shape breaking them must not reach them.
void check_invariants(const Shape& shape, const std::string& name) {
  const std::size_t n = shape.size();
  if (!shape.normals.empty() && shape.normals.size() != n)
    throw InputError::at(name, "", "cannot write: " + std::to_string(shape.normals.size()) + " normals for " +
                                       std::to_string(n) + " points");
  for (const Attribute& attribute : shape.attributes)
    if (attribute.size() != n)
      throw InputError::at(name, "", "cannot write: attribute '" + attribute.name() + "' has " +
                                         std::to_string(attribute.size()) + " values for " + std::to_string(n) +
                                         " points");
  for (const Triangle& t : shape.triangles)
    if (t[0] >= n || t[1] >= n || t[2] >= n)
      throw InputError::at(name, "", "cannot write: triangle index out of range");
}

// The temporaries being written, where a signal handler can reach them: fixed buffers (a handler
// may not allocate or follow a pointer that another thread frees), each published by its flag.
struct TemporarySlot {
  std::atomic<bool> in_use{false};
  std::array<char, 4096> path{};
};
constexpr std::size_t k_temporary_slots = 16;  // writes in flight at once: one per thread at most
std::array<TemporarySlot, k_temporary_slots> g_temporaries;
std::atomic_flag g_slots_lock = ATOMIC_FLAG_INIT;

// Holds a slot while its temporary exists; none when all are taken or the path is too long (the
// write still works, a signal then leaves that temporary behind).
class TemporaryRecord {
 public:
  explicit TemporaryRecord(const std::filesystem::path& temporary) {
    const std::string& text = temporary.native();
    if (text.size() >= TemporarySlot{}.path.size()) return;
    while (g_slots_lock.test_and_set(std::memory_order_acquire)) {
    }
    for (TemporarySlot& candidate : g_temporaries) {
      if (candidate.in_use.load(std::memory_order_relaxed)) continue;
      std::copy(text.begin(), text.end(), candidate.path.begin());
      candidate.path[text.size()] = '\0';
      candidate.in_use.store(true, std::memory_order_release);
      slot_ = &candidate;
      break;
    }
    g_slots_lock.clear(std::memory_order_release);
  }
  ~TemporaryRecord() {
    if (slot_) slot_->in_use.store(false, std::memory_order_release);
  }
  TemporaryRecord(const TemporaryRecord&) = delete;
  TemporaryRecord& operator=(const TemporaryRecord&) = delete;

 private:
  TemporarySlot* slot_ = nullptr;
};

}  // namespace

void remove_temporary_files() noexcept {
  for (TemporarySlot& slot : g_temporaries)
    if (slot.in_use.load(std::memory_order_acquire)) ::unlink(slot.path.data());
}

void replace_file(const std::filesystem::path& path, const std::function<void(const std::filesystem::path&)>& write_to) {
  std::filesystem::path temporary = path;
  temporary += ".tmp-" + std::to_string(::getpid());
  // Before the file exists, so that no moment has a temporary a signal would not remove.
  const TemporaryRecord record(temporary);
  std::error_code ignored;
  try {
    write_to(temporary);
  } catch (...) {
    std::filesystem::remove(temporary, ignored);
    throw;
  }
  std::error_code error;
  std::filesystem::rename(temporary, path, error);
  if (error) {
    std::filesystem::remove(temporary, ignored);
    throw InputError::at(path.string(), "", "cannot write: " + error.message());
  }
}

void write_shape(const Shape& shape, const std::filesystem::path& path, const WriteOptions& options) {
  const std::string name = path.string();
  check_invariants(shape, name);
  const Format format = options.format.value_or(format_from_extension(path).value_or(Format::Ply));
  if (format == Format::Pcd) throw InputError::at(name, "", "writing PCD is not supported (use .ply)");
  write_atomically(path, [&](const io::Sink& sink) {
    switch (format) {
      case Format::Ply: return io::write_ply(shape, options.ascii, name, sink);
      case Format::Stl: return sink(io::encode_stl(shape, name));
      case Format::Obj: return sink(io::encode_obj(shape));
      case Format::Off: return sink(io::encode_off(shape));
      case Format::Xyz: return sink(io::encode_xyz(shape));
      case Format::Pcd: break;  // refused above
    }
  });
}

void write_text_file(const std::filesystem::path& path, const std::string& text) {
  write_atomically(path, [&](const io::Sink& sink) { sink(text); });
}

}  // namespace scanfit
