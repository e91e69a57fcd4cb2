#include "export/partition.h"

#include <algorithm>
#include <numeric>
#include <string>

#include "scanfit/core/errors.h"

namespace scanfit::cad {
namespace {

constexpr std::uint32_t k_none = 0xffffffffu;

struct UnionFind {
  std::vector<std::uint32_t> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  std::uint32_t find(std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void join(std::uint32_t a, std::uint32_t b) {
    a = find(a), b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);  // the smaller root: deterministic
  }
};

// Half-edge h = 3 f + k runs from triangle f's corner k to corner k + 1.
std::uint32_t tail(const Shape& mesh, std::uint32_t h) { return mesh.triangles[h / 3][h % 3]; }
std::uint32_t head(const Shape& mesh, std::uint32_t h) { return mesh.triangles[h / 3][(h % 3 + 1) % 3]; }
std::uint32_t next_in_face(std::uint32_t h) { return h / 3 * 3 + (h % 3 + 1) % 3; }

// The opposite half-edge of each half-edge: the one of the other face on an edge of exactly two
// faces wound against it; k_none on the border, on edges of more faces and where the two faces
// are wound alike (an unoriented mesh: no side is left there).
std::vector<std::uint32_t> opposite_half_edges(const Shape& mesh) {
  const std::size_t count = 3 * mesh.triangles.size();
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed(count);
  for (std::uint32_t h = 0; h < count; ++h) {
    const std::uint64_t a = tail(mesh, h), b = head(mesh, h);
    keyed[h] = {std::min(a, b) << 32 | std::max(a, b), h};
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<std::uint32_t> opposite(count, k_none);
  for (std::size_t i = 0; i < count;) {
    std::size_t j = i;
    while (j < count && keyed[j].first == keyed[i].first) ++j;
    if (j - i == 2) {
      const std::uint32_t h = keyed[i].second, g = keyed[i + 1].second;
      if (tail(mesh, h) == head(mesh, g)) opposite[h] = g, opposite[g] = h;
    }
    i = j;
  }
  return opposite;
}

// Connected sets of faces of one label (-1 included) across paired edges, as a root per face.
std::vector<std::uint32_t> face_components(std::span<const std::int32_t> label, std::span<const std::uint32_t> opposite) {
  UnionFind sets(label.size());
  for (std::uint32_t h = 0; h < opposite.size(); ++h)
    if (opposite[h] != k_none && label[h / 3] == label[opposite[h] / 3]) sets.join(h / 3, opposite[h] / 3);
  std::vector<std::uint32_t> root(label.size());
  for (std::uint32_t f = 0; f < label.size(); ++f) root[f] = sets.find(f);
  return root;
}

// Smallest islands first, each relabelled to the label it shares the most edges with (ties: the
// smaller label), which then holds it for the islands after it. Returns whether any was.
bool absorb_islands_once(std::vector<std::int32_t>& label, std::span<const std::uint32_t> opposite,
                         std::size_t min_faces) {
  const std::vector<std::uint32_t> root = face_components(label, opposite);
  std::vector<std::uint32_t> order(label.size());
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return root[a] < root[b]; });
  std::vector<std::pair<std::size_t, std::size_t>> islands;  // (begin, end) into order
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j < order.size() && root[order[j]] == root[order[i]]) ++j;
    if (j - i < min_faces) islands.emplace_back(i, j);
    i = j;
  }
  std::stable_sort(islands.begin(), islands.end(),
                   [](const auto& a, const auto& b) { return a.second - a.first < b.second - b.first; });
  std::vector<std::pair<std::int32_t, std::size_t>> shared;
  bool changed = false;
  for (const auto& [begin, end] : islands) {
    const std::int32_t own = label[order[begin]];
    shared.clear();
    for (std::size_t i = begin; i < end; ++i)
      for (std::uint32_t k = 0; k < 3; ++k) {
        const std::uint32_t h = 3 * order[i] + k;
        if (opposite[h] == k_none || label[opposite[h] / 3] == own) continue;
        const std::int32_t other = label[opposite[h] / 3];
        const auto found = std::find_if(shared.begin(), shared.end(), [&](const auto& s) { return s.first == other; });
        if (found == shared.end()) shared.emplace_back(other, 1);
        else ++found->second;
      }
    // A piece of its own is too small to be a face: no region's.
    std::int32_t to = -1;
    if (!shared.empty())
      to = std::max_element(shared.begin(), shared.end(), [](const auto& a, const auto& b) {
             return a.second != b.second ? a.second < b.second : a.first > b.first;
           })->first;
    changed |= to != own;
    for (std::size_t i = begin; i < end; ++i) label[order[i]] = to;
  }
  return changed;
}

// Again while any island moves: an island absorbed into a neighbour that was an island itself
// and moved on is an island again.
void absorb_islands(std::vector<std::int32_t>& label, std::span<const std::uint32_t> opposite, std::size_t min_faces) {
  for (int pass = 0; pass < 16 && absorb_islands_once(label, opposite, min_faces); ++pass) {
  }
}

// A boundary record: one edge where two labels meet (or a label meets the border), kept once, in
// the direction of the half-edge of the smaller label (whose faces are then on its left).
struct Record {
  std::uint32_t from, to;
  std::int32_t left, right;
};

class Builder {
 public:
  Builder(const Shape& mesh, Partition& out) : mesh_(mesh), out_(out), opposite_(opposite_half_edges(mesh)) {}

  void run(std::size_t min_faces) {
    absorb_islands(out_.face_label, opposite_, min_faces);
    find_components();
    find_records();
    find_chains();
    find_loops();
  }

 private:
  bool on_boundary(std::uint32_t h) const {
    return label(h) >= 0 && (opposite_[h] == k_none || label(opposite_[h]) != label(h));
  }
  std::int32_t label(std::uint32_t h) const { return out_.face_label[h / 3]; }

  void find_components() {
    const std::vector<std::uint32_t> root = face_components(out_.face_label, opposite_);
    component_of_.assign(root.size(), k_none);
    std::vector<std::uint32_t> index_of_root(root.size(), k_none);
    for (std::uint32_t f = 0; f < root.size(); ++f) {
      if (out_.face_label[f] < 0) continue;
      std::uint32_t& index = index_of_root[root[f]];
      if (index == k_none) {
        index = static_cast<std::uint32_t>(out_.components.size());
        out_.components.push_back({out_.face_label[f], 0});
      }
      component_of_[f] = index;
      ++out_.components[index].faces;
    }
  }

  void find_records() {
    record_of_.assign(opposite_.size(), k_none);
    for (std::uint32_t h = 0; h < opposite_.size(); ++h) {
      if (!on_boundary(h)) continue;
      const std::int32_t other = opposite_[h] == k_none ? -1 : label(opposite_[h]);
      if (other >= 0 && other < label(h)) continue;  // the other side's half-edge owns it
      record_of_[h] = static_cast<std::uint32_t>(records_.size());
      if (other >= 0) record_of_[opposite_[h]] = record_of_[h];
      records_.push_back({tail(mesh_, h), head(mesh_, h), label(h), other});
    }
    // Records at each vertex (CSR), for following a chain through it.
    first_.assign(mesh_.size() + 1, 0);
    for (const Record& r : records_) ++first_[r.from + 1], ++first_[r.to + 1];
    std::partial_sum(first_.begin(), first_.end(), first_.begin());
    at_vertex_.resize(2 * records_.size());
    std::vector<std::uint32_t> fill(first_.begin(), first_.end() - 1);
    for (std::uint32_t r = 0; r < records_.size(); ++r)
      at_vertex_[fill[records_[r].from]++] = r, at_vertex_[fill[records_[r].to]++] = r;
  }

  // A chain passes through v when v has exactly one record in, one out, and both join the same labels.
  std::uint32_t passes_to(std::uint32_t v, std::uint32_t incoming) const {
    if (first_[v + 1] - first_[v] != 2) return k_none;
    const std::uint32_t a = at_vertex_[first_[v]], b = at_vertex_[first_[v] + 1];
    const std::uint32_t out = a == incoming ? b : a;
    const Record &in = records_[incoming], &o = records_[out];
    return o.from == v && in.to == v && o.left == in.left && o.right == in.right ? out : k_none;
  }

  void find_chains() {
    chain_of_.assign(records_.size(), {k_none, 0});
    std::vector<std::uint8_t> junction(mesh_.size(), 0);
    // A vertex on a record is a junction unless a chain passes through it (checked from its incoming record).
    for (const Record& r : records_) junction[r.from] = junction[r.to] = 1;
    for (std::uint32_t r = 0; r < records_.size(); ++r)
      if (passes_to(records_[r].to, r) != k_none) junction[records_[r].to] = 0;
    for (std::uint32_t r = 0; r < records_.size(); ++r)
      if (chain_of_[r].first == k_none && junction[records_[r].from]) walk(r, junction);
    for (std::uint32_t r = 0; r < records_.size(); ++r)  // closed chains through no junction
      if (chain_of_[r].first == k_none) {
        junction[records_[r].from] = 1;
        walk(r, junction);
      }
    for (std::uint32_t v = 0; v < junction.size(); ++v)
      if (junction[v]) out_.junctions.push_back(v);
  }

  void walk(std::uint32_t r, std::span<const std::uint8_t> junction) {
    Chain chain{.vertices = {records_[r].from}, .left = records_[r].left, .right = records_[r].right};
    const auto index = static_cast<std::uint32_t>(out_.chains.size());
    for (std::uint32_t position = 0; r != k_none && chain_of_[r].first == k_none; ++position) {
      chain_of_[r] = {index, position};
      chain.vertices.push_back(records_[r].to);
      if (junction[records_[r].to]) break;
      r = passes_to(records_[r].to, r);
    }
    out_.chains.push_back(std::move(chain));
  }

  // The region's boundary half-edge after h: turn about h's head through the region's faces.
  std::uint32_t next_boundary(std::uint32_t h) const {
    std::uint32_t e = next_in_face(h);
    for (std::size_t turns = 0; !on_boundary(e); ++turns) {
      if (turns > mesh_.triangles.size()) throw TopologyError("export: a region's border does not close");
      e = next_in_face(opposite_[e]);
    }
    return e;
  }

  void find_loops() {
    std::vector<std::uint8_t> seen(opposite_.size(), 0);
    std::vector<std::uint32_t> walked;
    for (std::uint32_t h0 = 0; h0 < opposite_.size(); ++h0) {
      if (!on_boundary(h0) || seen[h0]) continue;
      walked.clear();
      for (std::uint32_t h = h0; !seen[h]; h = next_boundary(h)) seen[h] = 1, walked.push_back(h);
      out_.loops.push_back(loop_of(walked));
    }
  }

  // The walked half-edges as chains: start where a chain's traversal starts, one entry per traversal.
  Loop loop_of(std::span<const std::uint32_t> walked) const {
    Loop loop{.region = label(walked[0]), .component = component_of_[walked[0] / 3]};
    const auto starts = [&](std::uint32_t h) {
      const auto [chain, position] = chain_of_[record_of_[h]];
      const bool forward = out_.chains[chain].left == label(h);
      return forward ? position == 0 : position + 2 == out_.chains[chain].vertices.size();
    };
    const auto first = std::find_if(walked.begin(), walked.end(), starts);
    if (first == walked.end()) throw TopologyError("export: a region's border runs through no chain's end");
    const std::size_t offset = static_cast<std::size_t>(first - walked.begin());
    for (std::size_t i = 0; i < walked.size(); ++i) {
      const std::uint32_t h = walked[(offset + i) % walked.size()];
      if (!starts(h)) continue;
      const std::uint32_t chain = chain_of_[record_of_[h]].first;
      loop.chains.emplace_back(chain, out_.chains[chain].left == label(h));
    }
    return loop;
  }

  const Shape& mesh_;
  Partition& out_;
  std::vector<std::uint32_t> opposite_;
  std::vector<std::uint32_t> component_of_;  // per face
  std::vector<Record> records_;
  std::vector<std::uint32_t> record_of_;  // per half-edge on a boundary
  std::vector<std::uint32_t> first_, at_vertex_;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> chain_of_;  // per record: (chain, position along it)
};

}  // namespace

Partition partition_mesh(const Shape& mesh, std::vector<std::int32_t> face_label, std::size_t min_faces) {
  if (face_label.size() != mesh.triangles.size())
    throw InputError("export: " + std::to_string(face_label.size()) + " face labels for " +
                     std::to_string(mesh.triangles.size()) + " faces");
  Partition out;
  out.face_label = std::move(face_label);
  Builder(mesh, out).run(min_faces);
  return out;
}

}  // namespace scanfit::cad
