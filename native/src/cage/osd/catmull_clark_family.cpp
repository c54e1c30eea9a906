#include "marionette/cage/osd/catmull_clark_family.h"

#include <opensubdiv/far/error.h>
#include <opensubdiv/far/patchMap.h>
#include <opensubdiv/far/patchTableFactory.h>
#include <opensubdiv/far/ptexIndices.h>
#include <opensubdiv/far/stencilTableFactory.h>
#include <opensubdiv/far/topologyDescriptor.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <string>

#include "marionette/error.h"

namespace marionette::cage::osd {

namespace Far = OpenSubdiv::Far;
namespace Sdc = OpenSubdiv::Sdc;

struct CatmullClarkFamily::Impl {
  std::unique_ptr<Far::TopologyRefiner> refiner;
  std::unique_ptr<const Far::PatchTable> patches;
  std::unique_ptr<Far::PatchMap> map;
  SparseRows stencils;          // (all refined vertices + local points) by cage vertices
  std::vector<int> ptex_base;   // ptex face -> cage face
  std::vector<int> first_ptex;  // cage face -> its first ptex face
  int num_controls = 0;
};

namespace {

// OpenSubdiv reports topology errors through a global callback; collect them
// so the exception can say what was wrong (construction is serialised).
std::mutex far_errors_mutex;
std::string far_errors;
void collect_far_error(Far::ErrorType, const char* message) {
  if (far_errors.size() < 2000) far_errors += std::string(message) + "; ";
}

void validate(int num_vertices, const std::vector<int>& sizes, const std::vector<int>& verts,
              const std::vector<std::array<int, 2>>& creases, const std::vector<double>& sharpness,
              const std::vector<int>& corners, const std::vector<double>& corner_sharpness) {
  require(num_vertices > 0 && !sizes.empty(), "catmull-clark cage: empty cage (no vertices or no faces)");
  size_t total = 0;
  for (int s : sizes) {
    require(s >= 3, "catmull-clark cage: every face needs at least 3 vertices");
    total += size_t(s);
  }
  require(total == verts.size(), "catmull-clark cage: face_vertices has " + std::to_string(verts.size()) +
                                     " entries, face_sizes sum to " + std::to_string(total));
  size_t k = 0;
  for (int s : sizes) {
    for (int i = 0; i < s; ++i) {
      const int a = verts[k + i];
      require(a >= 0 && a < num_vertices, "catmull-clark cage: vertex index " + std::to_string(a) +
                                              " out of range [0, " + std::to_string(num_vertices) + ")");
      for (int j = 0; j < i; ++j)
        require(verts[k + j] != a, "catmull-clark cage: a face repeats vertex " + std::to_string(a));
    }
    k += size_t(s);
  }
  require(creases.size() == sharpness.size(), "catmull-clark cage: crease edges and sharpness differ in length");
  for (size_t e = 0; e < creases.size(); ++e) {
    for (int a : creases[e])
      require(a >= 0 && a < num_vertices, "catmull-clark cage: crease vertex index out of range");
    require(std::isfinite(sharpness[e]) && sharpness[e] >= 0, "catmull-clark cage: sharpness must be finite, >= 0");
  }
  require(corners.size() == corner_sharpness.size(),
          "catmull-clark cage: corner vertices and corner sharpness differ in length");
  for (size_t k = 0; k < corners.size(); ++k) {
    require(corners[k] >= 0 && corners[k] < num_vertices, "catmull-clark cage: corner vertex index out of range");
    require(std::isfinite(corner_sharpness[k]) && corner_sharpness[k] >= 0,
            "catmull-clark cage: corner sharpness must be finite, >= 0");
  }
}

SparseRows to_sparse(const Far::StencilTableReal<double>& table, int num_controls) {
  std::vector<Eigen::Triplet<double, int>> triplets;
  const auto& sizes = table.GetSizes();
  const auto& offsets = table.GetOffsets();
  const auto& indices = table.GetControlIndices();
  const auto& weights = table.GetWeights();
  triplets.reserve(indices.size());
  for (int s = 0; s < table.GetNumStencils(); ++s)
    for (int i = 0; i < sizes[s]; ++i)
      triplets.emplace_back(s, indices[offsets[s] + i], weights[offsets[s] + i]);
  SparseRows S(table.GetNumStencils(), num_controls);
  S.setFromTriplets(triplets.begin(), triplets.end());
  return S;
}

}  // namespace

CatmullClarkFamily::CatmullClarkFamily(int num_vertices, const std::vector<int>& face_sizes,
                                       const std::vector<int>& face_vertices,
                                       const std::vector<std::array<int, 2>>& crease_edges,
                                       const std::vector<double>& crease_sharpness,
                                       const std::vector<int>& corner_vertices,
                                       const std::vector<double>& corner_sharpness,
                                       const CatmullClarkOptions& options)
    : impl_(std::make_unique<Impl>()) {
  validate(num_vertices, face_sizes, face_vertices, crease_edges, crease_sharpness, corner_vertices,
           corner_sharpness);
  require(options.isolation >= 1 && options.isolation <= 10, "catmull-clark cage: isolation must be in 1..10");
  auto& m = *impl_;
  m.num_controls = num_vertices;

  std::vector<int> crease_pairs;
  std::vector<float> crease_weights;
  for (size_t e = 0; e < crease_edges.size(); ++e) {
    crease_pairs.insert(crease_pairs.end(), crease_edges[e].begin(), crease_edges[e].end());
    crease_weights.push_back(float(crease_sharpness[e]));
  }
  Far::TopologyDescriptor desc;
  desc.numVertices = num_vertices;
  desc.numFaces = int(face_sizes.size());
  desc.numVertsPerFace = face_sizes.data();
  desc.vertIndicesPerFace = face_vertices.data();
  desc.numCreases = int(crease_weights.size());
  desc.creaseVertexIndexPairs = crease_pairs.data();
  desc.creaseWeights = crease_weights.data();
  const std::vector<float> corner_weights(corner_sharpness.begin(), corner_sharpness.end());
  desc.numCorners = int(corner_weights.size());
  desc.cornerVertexIndices = corner_vertices.data();
  desc.cornerWeights = corner_weights.data();

  Sdc::Options sdc;
  sdc.SetVtxBoundaryInterpolation(options.keep_corners ? Sdc::Options::VTX_BOUNDARY_EDGE_AND_CORNER
                                                       : Sdc::Options::VTX_BOUNDARY_EDGE_ONLY);
  using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
  {
    std::lock_guard<std::mutex> lock(far_errors_mutex);
    far_errors.clear();
    Far::SetErrorCallback(collect_far_error);
    m.refiner.reset(Factory::Create(desc, Factory::Options(Sdc::SCHEME_CATMARK, sdc)));
    Far::SetErrorCallback(nullptr);
    require(m.refiner != nullptr, "catmull-clark cage: OpenSubdiv rejected the topology: " + far_errors);
  }
  const Far::TopologyLevel& base = m.refiner->GetLevel(0);
  for (int e = 0; e < base.GetNumEdges(); ++e)
    require(!base.IsEdgeNonManifold(e), "catmull-clark cage: non-manifold edge (more than two faces)");
  for (int v = 0; v < base.GetNumVertices(); ++v)
    require(!base.IsVertexNonManifold(v), "catmull-clark cage: non-manifold or unused vertex " + std::to_string(v));
  for (const auto& c : crease_edges)
    require(base.FindEdge(c[0], c[1]) != Far::INDEX_INVALID, "catmull-clark cage: crease pair is not a cage edge");

  Far::PatchTableFactory::Options po(options.isolation);
  po.SetEndCapType(Far::PatchTableFactory::Options::ENDCAP_GREGORY_BASIS);
  po.SetPatchPrecision<double>();
  // Infinitely sharp creases as exact regular (boundary) B-spline patches
  // rather than isolated to the last level and approximated by end caps there.
  po.useInfSharpPatch = true;
  m.refiner->RefineAdaptive(po.GetRefineAdaptiveOptions());
  m.patches.reset(Far::PatchTableFactory::Create(*m.refiner, po));
  m.map = std::make_unique<Far::PatchMap>(*m.patches);

  // Stencils for every vertex of every level (level 0 included, the index space
  // of GetPatchVertices), then the end caps' local points appended.
  using StencilFactory = Far::StencilTableFactoryReal<double>;
  StencilFactory::Options so;
  so.generateOffsets = true;
  so.generateControlVerts = true;
  so.generateIntermediateLevels = true;
  so.factorizeIntermediateLevels = true;
  so.maxLevel = options.isolation;
  std::unique_ptr<const Far::StencilTableReal<double>> table(StencilFactory::Create(*m.refiner, so));
  const auto* local = m.patches->GetLocalPointStencilTable<double>();
  if (local && local->GetNumStencils() > 0)
    table.reset(StencilFactory::AppendLocalPointStencilTable(*m.refiner, table.get(), local, true));
  require(table->GetNumStencils() == m.refiner->GetNumVerticesTotal() + m.patches->GetNumLocalPoints(),
          "catmull-clark cage: internal stencil count mismatch");
  m.stencils = to_sparse(*table, num_vertices);

  Far::PtexIndices ptex(*m.refiner);
  for (int f = 0; f < base.GetNumFaces(); ++f) {
    m.first_ptex.push_back(ptex.GetFaceId(f));
    const int count = base.GetFaceVertices(f).size() == 4 ? 1 : base.GetFaceVertices(f).size();
    for (int i = 0; i < count; ++i) m.ptex_base.push_back(f);
  }
}

namespace {
template <typename V>
std::vector<typename V::Scalar> to_vector(const V& v) {
  return std::vector<typename V::Scalar>(v.data(), v.data() + v.size());
}
std::vector<std::array<int, 2>> to_pairs(const Eigen::Ref<const CatmullClarkFamily::IndexPairs>& e) {
  std::vector<std::array<int, 2>> pairs(size_t(e.rows()));
  for (Eigen::Index i = 0; i < e.rows(); ++i) pairs[size_t(i)] = {e(i, 0), e(i, 1)};
  return pairs;
}
}  // namespace

// The topology goes into OpenSubdiv's own tables either way: one copy here is noise.
CatmullClarkFamily::CatmullClarkFamily(int num_vertices, const Eigen::Ref<const Eigen::VectorXi>& face_sizes,
                                       const Eigen::Ref<const Eigen::VectorXi>& face_vertices,
                                       const Eigen::Ref<const IndexPairs>& crease_edges,
                                       const Eigen::Ref<const Eigen::VectorXd>& crease_sharpness,
                                       const Eigen::Ref<const Eigen::VectorXi>& corner_vertices,
                                       const Eigen::Ref<const Eigen::VectorXd>& corner_sharpness,
                                       const CatmullClarkOptions& options)
    : CatmullClarkFamily(num_vertices, to_vector(face_sizes), to_vector(face_vertices), to_pairs(crease_edges),
                         to_vector(crease_sharpness), to_vector(corner_vertices), to_vector(corner_sharpness),
                         options) {}

CatmullClarkFamily::~CatmullClarkFamily() = default;

int CatmullClarkFamily::num_faces() const { return int(impl_->ptex_base.size()); }
int CatmullClarkFamily::num_controls() const { return impl_->num_controls; }
const SparseRows& CatmullClarkFamily::patch_points() const { return impl_->stencils; }
int CatmullClarkFamily::base_face(int ptex_face) const { return impl_->ptex_base.at(size_t(ptex_face)); }
int CatmullClarkFamily::first_ptex_face(int base_face) const { return impl_->first_ptex.at(size_t(base_face)); }

namespace {
Far::PatchTable::PatchHandle handle_of(const SurfaceFamily::PatchRef& ref) {
  Far::PatchTable::PatchHandle h;
  h.arrayIndex = ref.array;
  h.patchIndex = ref.patch;
  h.vertIndex = ref.vertex;
  return h;
}
}  // namespace

void CatmullClarkFamily::basis(int face, double u, double v, PatchBasis& b, bool second) const {
  const PatchRef ref = locate(face, u, v);
  if (!second) return basis_at(ref, face, u, v, b);
  const auto handle = handle_of(ref);
  const auto cvs = impl_->patches->GetPatchVertices(handle);
  b.count = cvs.size();
  impl_->patches->EvaluateBasis(handle, std::clamp(u, 0.0, 1.0), std::clamp(v, 0.0, 1.0), b.wP, b.wDu, b.wDv,
                                b.wDuu, b.wDuv, b.wDvv);
  for (int i = 0; i < b.count; ++i) b.index[i] = cvs[i];
}

SurfaceFamily::PatchRef CatmullClarkFamily::locate(int face, double u, double v) const {
  require(face >= 0 && face < num_faces(), "catmull-clark cage: face index out of range");
  const Far::PatchTable::PatchHandle* h =
      impl_->map->FindPatch(face, std::clamp(u, 0.0, 1.0), std::clamp(v, 0.0, 1.0));
  require(h != nullptr, "catmull-clark cage: no patch at face " + std::to_string(face));
  return {h->arrayIndex, h->patchIndex, h->vertIndex};
}

void CatmullClarkFamily::basis_at(const PatchRef& ref, int, double u, double v, PatchBasis& b) const {
  const auto handle = handle_of(ref);
  const auto cvs = impl_->patches->GetPatchVertices(handle);
  b.count = cvs.size();
  impl_->patches->EvaluateBasis(handle, std::clamp(u, 0.0, 1.0), std::clamp(v, 0.0, 1.0), b.wP, b.wDu, b.wDv);
  for (int i = 0; i < b.count; ++i) b.index[i] = cvs[i];
}

}  // namespace marionette::cage::osd

