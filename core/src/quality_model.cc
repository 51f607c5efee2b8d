#include "gads/core/quality_model.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>

#include "gads/core/check.h"
#include "gads/core/validate.h"

namespace gads {

bool QualityLayout::IsValid(std::string* error) const {
  Checker c(error);
  c.Require(num_angles >= 1, "num_angles", num_angles, "must be >= 1");
  c.Require(num_depths >= 1, "num_depths", num_depths, "must be >= 1");
  c.Require(stride >= 1, "stride", stride, "must be >= 1");
  return c.ok();
}

void QualityTensor::Resize(int new_rows, int new_cols, int new_num_angles,
                           int new_num_depths, int new_stride) {
  GADS_THROW_UNLESS(new_rows >= 0 && new_cols >= 0,
                    "QualityTensor::Resize: grid " << new_rows << " x " << new_cols
                                                   << " must not be negative");
  GADS_THROW_UNLESS(new_num_angles >= 1 && new_num_depths >= 1,
                    "QualityTensor::Resize: num_angles = " << new_num_angles
                        << ", num_depths = " << new_num_depths << " must be >= 1");
  GADS_THROW_UNLESS(new_stride >= 1,
                    "QualityTensor::Resize: stride = " << new_stride << " must be >= 1");
  rows = new_rows;
  cols = new_cols;
  num_angles = new_num_angles;
  num_depths = new_num_depths;
  stride = new_stride;
  const std::size_t cells =
      static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols) *
      static_cast<std::size_t>(num_angles);
  // std::vector::resize keeps its capacity, so an unchanged size allocates
  // nothing.
  quality.resize(cells * static_cast<std::size_t>(num_depths));
  top_depth.resize(cells);
  opening.resize(cells);
  depth_offsets.resize(static_cast<std::size_t>(num_depths));
}

Grasp4 DecodeGrasp(const QualityTensor& tensor, std::size_t i) {
  GADS_THROW_UNLESS(i < tensor.size(),
                    "DecodeGrasp: index " << i << " outside the tensor of "
                                          << tensor.size() << " entries");
  GADS_INVARIANT(tensor.depth_offsets.size() == static_cast<std::size_t>(tensor.num_depths) &&
                     tensor.top_depth.size() * tensor.num_depths == tensor.size() &&
                     tensor.opening.size() == tensor.top_depth.size(),
                 "DecodeGrasp: tensor arrays are inconsistent with its layout "
                 "(use QualityTensor::Resize)");
  const std::size_t K = static_cast<std::size_t>(tensor.num_depths);
  const std::size_t L = static_cast<std::size_t>(tensor.num_angles);
  const std::size_t C = static_cast<std::size_t>(tensor.cols);
  const std::size_t k = i % K;
  const std::size_t cell = i / K;  // (r * cols + c) * L + a
  const std::size_t a = cell % L;
  const std::size_t centre = cell / L;
  const std::size_t c = centre % C;
  const std::size_t r = centre / C;
  Grasp4 g;
  g.u = static_cast<double>(c * tensor.stride + tensor.stride / 2);
  g.v = static_cast<double>(r * tensor.stride + tensor.stride / 2);
  g.angle = static_cast<double>(a) * M_PI / static_cast<double>(L);
  g.depth = static_cast<double>(tensor.top_depth[cell]) +
            static_cast<double>(tensor.depth_offsets[k]);
  g.opening = tensor.opening[cell];
  g.quality = tensor.quality[i];
  return g;
}

namespace {

// Pushes `v` into the min-heap `heap` of the largest entries when it beats the smallest.
inline void OfferTopK(float v, std::vector<float>* heap) {
  if (!(v > heap->front())) return;
  std::pop_heap(heap->begin(), heap->end(), std::greater<float>());
  heap->back() = v;
  std::push_heap(heap->begin(), heap->end(), std::greater<float>());
}

// Number of entries of the centres that `centre_mask` leaves out (0: none or no mask).
std::size_t MaskedOutEntries(const QualityTensor& tensor, const cv::Mat* centre_mask) {
  if (centre_mask == nullptr) return 0;
  const std::size_t per_centre = static_cast<std::size_t>(tensor.num_angles) * tensor.num_depths;
  const std::size_t centres = static_cast<std::size_t>(tensor.rows) * tensor.cols;
  return (centres - static_cast<std::size_t>(cv::countNonZero(*centre_mask))) * per_centre;
}

// Throws InputError (prefixed by `who`) unless `centre_mask` (when given) is a
// continuous CV_8UC1 of the tensor's grid.
void CheckCentreMask(const QualityTensor& tensor, const cv::Mat* centre_mask, const char* who) {
  if (centre_mask == nullptr) return;
  GADS_THROW_UNLESS(centre_mask->type() == CV_8UC1 && centre_mask->rows == tensor.rows &&
                        centre_mask->cols == tensor.cols && centre_mask->isContinuous(),
                    who << ": centre_mask must be a continuous CV_8UC1 of the grid's "
                        << tensor.rows << " x " << tensor.cols << " centres");
}

// The mean of the heap's entries, summed largest first in double (exact for
// these float values whatever the order).
double MeanOfHeap(std::vector<float>* heap) {
  std::sort(heap->begin(), heap->end(), std::greater<float>());
  double sum = 0.0;
  for (float v : *heap) sum += v;
  return sum / static_cast<double>(heap->size());
}

}  // namespace

double TopKMean(const QualityTensor& tensor, int k, std::vector<float>* buffer,
                const cv::Mat* centre_mask) {
  GADS_THROW_UNLESS(k >= 1, "TopKMean: k = " << k << " must be >= 1");
  GADS_THROW_UNLESS(buffer != nullptr, "TopKMean: buffer must not be null");
  const std::vector<float>& q = tensor.quality;
  if (q.empty()) return 0.0;
  CheckCentreMask(tensor, centre_mask, "TopKMean");
  const std::size_t kk = std::min<std::size_t>(static_cast<std::size_t>(k), q.size());
  // One pass with a min-heap of the kk largest entries seen so far (no copy
  // of the tensor): an entry enters only when it beats the heap's smallest,
  // which in a mostly-zero tensor is one comparison per entry. With a mask
  // holding at least kk masked-out (zero) entries, the heap starts with kk
  // zeros and only the unmasked centres are read: qualities are >= 0, so the
  // result is the same.
  if (MaskedOutEntries(tensor, centre_mask) >= kk) {
    buffer->assign(kk, 0.0f);
    const std::size_t per_centre = static_cast<std::size_t>(tensor.num_angles) * tensor.num_depths;
    const std::uint8_t* mask = centre_mask->ptr<std::uint8_t>(0);
    const std::size_t centres = static_cast<std::size_t>(tensor.rows) * tensor.cols;
    for (std::size_t c = 0; c < centres; ++c) {
      if (mask[c] == 0) continue;
      const float* cell = q.data() + c * per_centre;
      for (std::size_t j = 0; j < per_centre; ++j) OfferTopK(cell[j], buffer);
    }
  } else {
    buffer->assign(q.begin(), q.begin() + static_cast<std::ptrdiff_t>(kk));
    std::make_heap(buffer->begin(), buffer->end(), std::greater<float>());
    for (std::size_t i = kk; i < q.size(); ++i) OfferTopK(q[i], buffer);
  }
  return MeanOfHeap(buffer);
}

double TopKCentreMean(const QualityTensor& tensor, int k, std::vector<float>* buffer,
                      const cv::Mat* centre_mask) {
  GADS_THROW_UNLESS(k >= 1, "TopKCentreMean: k = " << k << " must be >= 1");
  GADS_THROW_UNLESS(buffer != nullptr, "TopKCentreMean: buffer must not be null");
  const std::size_t centres = static_cast<std::size_t>(tensor.rows) * tensor.cols;
  if (centres == 0 || tensor.quality.empty()) return 0.0;
  CheckCentreMask(tensor, centre_mask, "TopKCentreMean");
  const std::size_t kk = std::min<std::size_t>(static_cast<std::size_t>(k), centres);
  const std::size_t per_centre = static_cast<std::size_t>(tensor.num_angles) * tensor.num_depths;
  const std::uint8_t* mask = centre_mask != nullptr ? centre_mask->ptr<std::uint8_t>(0) : nullptr;
  buffer->assign(kk, 0.0f);  // qualities are >= 0: a centre below every kept one changes nothing
  for (std::size_t c = 0; c < centres; ++c) {
    if (mask != nullptr && mask[c] == 0) continue;  // 0 by the model contract
    const float* cell = tensor.quality.data() + c * per_centre;
    OfferTopK(*std::max_element(cell, cell + per_centre), buffer);
  }
  return MeanOfHeap(buffer);
}

}  // namespace gads
