// The file's order of the points changes neither the results nor (bench/matrix.sh) the speed: the
// stages work in the scan context's spatial order and write back in the input's.

#include <algorithm>
#include <array>
#include <cstring>
#include <map>

#include <fmt/format.h>

#include "cli/cli_fixture.h"
#include "scanfit/io/read.h"

namespace {

using namespace scanfit;
using scanfit::test::Cli;
using scanfit::test::Outcome;
namespace fs = std::filesystem;

using Key = std::array<float, 3>;
Key key(const Eigen::Vector3f& p) { return {p.x(), p.y(), p.z()}; }

class FileOrder : public Cli {
 protected:
  // smooth, analyze and segment of `input` into `tag`-smooth.ply, -analyzed.ply and -seg.ply.
  void run_stages(const fs::path& input, const std::string& tag) const {
    const std::string base = (dir_ / tag).string();
    for (const std::string& args : {fmt::format("smooth {} {}-smooth.ply -q", input.string(), base),
                                    fmt::format("analyze {} {}-analyzed.ply -q", input.string(), base),
                                    fmt::format("segment {} {}-seg.ply -q", input.string(), base)}) {
      const Outcome o = run(args);
      ASSERT_EQ(o.status, 0) << args << ": " << o.err;
    }
  }
};

// The multi-part scene, once in scanner order and once shuffled (the same points): every output
// point, found by its input position, has the same smoothed position, curvature and region to the
// last bit, and each output is in its own input's order.
TEST_F(FileOrder, ShuffledScanGivesTheSameResultsPointForPoint) {
  const fs::path ordered = dir_ / "ordered.ply", mixed = dir_ / "mixed.ply";
  ASSERT_EQ(run("generate scene " + ordered.string() + " --n 30000 -q").status, 0);
  ASSERT_EQ(run("generate scene " + mixed.string() + " --n 30000 --shuffle -q").status, 0);
  run_stages(ordered, "a");
  run_stages(mixed, "b");
  const Shape input_a = read_shape(ordered).shape, input_b = read_shape(mixed).shape;
  ASSERT_EQ(input_a.size(), input_b.size());
  // Where each of a's points is in b (the positions are distinct: noise).
  std::map<Key, std::size_t> in_b;
  for (std::size_t i = 0; i < input_b.size(); ++i) in_b[key(input_b.positions[i])] = i;
  ASSERT_EQ(in_b.size(), input_b.size());
  std::vector<std::size_t> b_of(input_a.size());
  std::size_t moved = 0;
  for (std::size_t i = 0; i < input_a.size(); ++i) {
    const auto found = in_b.find(key(input_a.positions[i]));
    ASSERT_NE(found, in_b.end()) << i;
    b_of[i] = found->second;
    moved += b_of[i] != i ? 1 : 0;
  }
  EXPECT_GT(moved, input_a.size() * 9 / 10);

  for (const char* stage : {"smooth", "analyzed", "seg"}) {
    SCOPED_TRACE(stage);
    const Shape a = read_shape(dir_ / fmt::format("a-{}.ply", stage)).shape;
    const Shape b = read_shape(dir_ / fmt::format("b-{}.ply", stage)).shape;
    ASSERT_EQ(a.size(), input_a.size());
    ASSERT_EQ(b.size(), input_b.size());
    std::size_t differ = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
      const std::size_t j = b_of[i];
      bool same = a.positions[i] == b.positions[j] && a.normals[i] == b.normals[j];
      for (const Attribute& column : a.attributes) {
        const Attribute* other = b.attributes.find(column.name());
        same = same && other && other->type() == column.type() &&
               std::memcmp(column.bytes(i), other->bytes(j), scalar_size(column.type())) == 0;
      }
      differ += same ? 0 : 1;
    }
    EXPECT_EQ(differ, 0u);
    // Written back in the input's order: a's unmoved points (analyze, segment) are its input's.
    if (std::string(stage) != "smooth") EXPECT_TRUE(std::ranges::equal(a.positions, input_a.positions));
  }
}

}  // namespace
