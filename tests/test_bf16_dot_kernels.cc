// The AVX512-BF16 products of the fused attention (matcher/bf16_dot_kernels.h)
// against libtorch in float32 on the same bfloat16 operands: register-block
// tails (rows, keys, columns and output rows that are no multiple of the
// blocks), strided layouts, odd row counts, several heads and threads.
#include <gtest/gtest.h>

#include <torch/torch.h>

#include <cstdint>
#include <string>
#include <vector>

#include "matcher/attention_softmax.h"
#include "matcher/bf16_dot_kernels.h"
#include "matcher/fast_math.h"

namespace sceneglue {
namespace {

uint16_t* Bits(const torch::Tensor& t) { return reinterpret_cast<uint16_t*>(t.data_ptr<at::BFloat16>()); }

#define SKIP_WITHOUT_KERNELS()                                                                               \
  if (!Bfloat16DotKernelsApply())                                                                            \
  GTEST_SKIP() << "the bfloat16 dot kernels do not run on this CPU (no AVX512-BF16, or AMX, where oneDNN's " \
                  "GEMMs are used)"

struct SimilarityCase {
  int64_t heads, rows, dim, keys;
};

TEST(Bfloat16DotKernels, SimilarityIsTheRoundedProductWithItsRowMaxima) {
  SKIP_WITHOUT_KERNELS();
  torch::manual_seed(40);
  // Rows around the 6-row block and the 128-row thread item, keys around the 64-key block.
  const std::vector<SimilarityCase> cases = {{3, 131, 64, 70}, {1, 7, 2, 1}, {2, 20, 16, 129}, {4, 256, 64, 2050}};
  for (const SimilarityCase& c : cases) {
    SCOPED_TRACE("rows " + std::to_string(c.rows) + " dim " + std::to_string(c.dim) + " keys " +
                 std::to_string(c.keys));
    // Strided operands: queries' rows 3 elements apart beyond dim, the keys' rows 5 beyond keys.
    const torch::Tensor q_store = (torch::randn({c.heads, c.rows, c.dim + 3}) * 2).to(torch::kBFloat16);
    const torch::Tensor kt_store = (torch::randn({c.heads, c.dim, c.keys + 5}) * 2).to(torch::kBFloat16);
    const torch::Tensor q = q_store.narrow(2, 0, c.dim), kt = kt_store.narrow(2, 0, c.keys);
    torch::Tensor pairs = torch::empty({c.heads, c.dim / 2, PaddedKeyCount(c.keys)}, torch::kInt32);
    PackKeyPairs(Bits(kt_store), {kt_store.stride(1), kt_store.stride(0)}, c.heads, c.dim, c.keys,
                 reinterpret_cast<uint32_t*>(pairs.data_ptr<int32_t>()), 2);
    torch::Tensor out_store = torch::full({c.heads, c.rows, c.keys + 7}, 99.0, torch::kBFloat16);
    torch::Tensor row_max = torch::empty({c.heads, c.rows});
    SimilarityRowsBfloat16(Bits(q_store), {q_store.stride(1), q_store.stride(0)},
                           reinterpret_cast<const uint32_t*>(pairs.data_ptr<int32_t>()), c.heads, c.rows, c.dim, c.keys,
                           Bits(out_store), {out_store.stride(1), out_store.stride(0)}, row_max.data_ptr<float>(), 2);
    const torch::Tensor expected = at::bmm(q.to(torch::kFloat32), kt.to(torch::kFloat32));
    const torch::Tensor got = out_store.narrow(2, 0, c.keys).to(torch::kFloat32);
    // Float sums in another order, then one rounding: within one bfloat16 step, nearly all equal.
    EXPECT_LE(((got - expected).abs() - expected.abs() / 128).max().item<double>(), 1e-3);
    EXPECT_GT(got.eq(expected.to(torch::kBFloat16).to(torch::kFloat32)).to(torch::kFloat32).mean().item<double>(),
              0.99);
    EXPECT_TRUE(torch::equal(row_max, std::get<0>(got.max(2))));
    // Nothing written past the keys.
    EXPECT_TRUE(out_store.narrow(2, c.keys, 7).to(torch::kFloat32).eq(99.0).all().item<bool>());
  }
}

TEST(Bfloat16DotKernels, ScaledRowPairsAreTheRoundedProductsPairedByRow) {
  SKIP_WITHOUT_KERNELS();
  torch::manual_seed(41);
  const int64_t heads = 2, rows = 7, dim = 19;  // odd rows: the last pair's high half is zero
  const torch::Tensor values = torch::randn({heads, rows, dim + 2}).to(torch::kBFloat16);
  const torch::Tensor weights = torch::rand({heads, rows});
  std::vector<uint32_t> pairs(heads * (rows + 1) / 2 * (dim + 1), 0xFFFFFFFFu);
  PackScaledRowPairs(Bits(values), {values.stride(1), values.stride(0)}, heads, rows, dim, weights.data_ptr<float>(),
                     pairs.data(), 2);
  const torch::Tensor values32 = values.to(torch::kFloat32);
  const auto v = values32.accessor<float, 3>();
  const auto w = weights.accessor<float, 2>();
  for (int64_t h = 0; h < heads; ++h) {
    for (int64_t t = 0; t < rows + 1; ++t) {
      for (int64_t r = 0; r <= dim; ++r) {
        const uint32_t pair = pairs[(h * ((rows + 1) / 2) + t / 2) * (dim + 1) + r];
        const uint16_t got = t % 2 == 0 ? static_cast<uint16_t>(pair & 0xFFFFu) : static_cast<uint16_t>(pair >> 16);
        const uint16_t expected = t == rows ? 0 : FloatToBfloat16(r < dim ? v[h][t][r] * w[h][t] : w[h][t]);
        ASSERT_EQ(got, expected) << "head " << h << " row " << t << " column " << r;
      }
    }
  }
}

struct ColumnCase {
  int64_t heads, rows, dim, cols;
};

TEST(Bfloat16DotKernels, ColumnProductsAccumulateTheTransposedProduct) {
  SKIP_WITHOUT_KERNELS();
  torch::manual_seed(42);
  // Odd and even rows, output rows 65 (5 x 13), 14 and 3, columns around the 32-column block and 256-column item.
  const std::vector<ColumnCase> cases = {{4, 512, 64, 2050}, {2, 37, 13, 70}, {1, 1, 2, 1}, {3, 64, 64, 257}};
  for (const ColumnCase& c : cases) {
    SCOPED_TRACE("rows " + std::to_string(c.rows) + " dim " + std::to_string(c.dim) + " cols " +
                 std::to_string(c.cols));
    const torch::Tensor values = torch::randn({c.heads, c.rows, c.dim}).to(torch::kBFloat16);
    const torch::Tensor weights = torch::rand({c.heads, c.rows});
    const torch::Tensor p_store = torch::rand({c.heads, c.rows, c.cols + 9}).to(torch::kBFloat16);
    const int64_t out_rows = c.dim + 1;
    torch::Tensor pairs = torch::empty({c.heads, (c.rows + 1) / 2, out_rows}, torch::kInt32);
    uint32_t* pair_bits = reinterpret_cast<uint32_t*>(pairs.data_ptr<int32_t>());
    PackScaledRowPairs(Bits(values), {values.stride(1), values.stride(0)}, c.heads, c.rows, c.dim,
                       weights.data_ptr<float>(), pair_bits, 2);
    const torch::Tensor start = torch::randn({c.heads, out_rows, c.cols});
    torch::Tensor acc = start.clone();
    AccumulateColumnProductsBfloat16(pair_bits, c.heads, out_rows, c.rows, Bits(p_store),
                                     {p_store.stride(1), p_store.stride(0)}, c.cols, acc.data_ptr<float>(), 2);
    const torch::Tensor a = torch::cat({(values.to(torch::kFloat32) * weights.unsqueeze(2)).to(torch::kBFloat16),
                                        weights.unsqueeze(2).to(torch::kBFloat16)},
                                       2)
                                .to(torch::kFloat32);  // [H x T x (D+1)]
    const torch::Tensor p = p_store.narrow(2, 0, c.cols).to(torch::kFloat32);
    const torch::Tensor expected = start.to(torch::kDouble) + at::bmm(a.transpose(1, 2), p).to(torch::kDouble);
    // Exact products, float sums: relative to the sum of magnitudes, ~1e-6.
    const torch::Tensor magnitude =
        start.abs().to(torch::kDouble) + at::bmm(a.abs().transpose(1, 2), p).to(torch::kDouble);
    EXPECT_LT(((acc.to(torch::kDouble) - expected).abs() / (magnitude + 1e-30)).max().item<double>(), 1e-5);
  }
}

TEST(Bfloat16DotKernels, SoftmaxFromTheKernelsMaximaEqualsTheOneThatSearchesThem) {
  if (!AttentionSoftmaxHasAvx512Bf16Kernel()) GTEST_SKIP() << "this CPU has no AVX512-BF16";
  torch::manual_seed(43);
  const int64_t rows = 11, cols = 2050, stride = 2080;  // padded rows, as the bidirectional attention's tiles
  const torch::Tensor logits = (torch::randn({rows, stride}) * 20).to(torch::kBFloat16);
  torch::Tensor searched = logits.narrow(1, 0, cols).contiguous(), given = logits.clone();
  const torch::Tensor maxima = std::get<0>(searched.to(torch::kFloat32).max(1)).contiguous();
  torch::Tensor inverse_searched = torch::empty({rows}), inverse_given = torch::empty({rows});
  torch::Tensor shifts_searched = torch::empty({rows}), shifts_given = torch::empty({rows});
  ExpShiftRowsInPlace(Bits(searched), rows, cols, 0.125f, inverse_searched.data_ptr<float>(), 2,
                      shifts_searched.data_ptr<float>());
  ExpShiftRowsInPlaceFromMaxima(Bits(given), rows, cols, stride, 0.125f, maxima.data_ptr<float>(),
                                inverse_given.data_ptr<float>(), 2, shifts_given.data_ptr<float>());
  EXPECT_TRUE(torch::equal(given.narrow(1, 0, cols), searched));
  EXPECT_TRUE(torch::equal(given.narrow(1, cols, stride - cols), logits.narrow(1, cols, stride - cols)));
  EXPECT_TRUE(torch::equal(inverse_given, inverse_searched));
  EXPECT_TRUE(torch::equal(shifts_given, shifts_searched));
}

TEST(Bfloat16DotKernels, RejectBadShapes) {
  SKIP_WITHOUT_KERNELS();
  uint16_t keys[8] = {};
  uint32_t pairs[64] = {};
  EXPECT_THROW(PackKeyPairs(keys, {4, 8}, 1, 3, 2, pairs, 1), std::exception);  // odd dim
  EXPECT_THROW(PackKeyPairs(keys, {1, 8}, 1, 2, 2, pairs, 1), std::exception);  // row stride < keys
  float row_max[2];
  uint16_t out[8];
  EXPECT_THROW(SimilarityRowsBfloat16(keys, {2, 4}, pairs, 1, 2, 2, 4, out, {2, 8}, row_max, 1),
               std::exception);  // similarity row stride < keys
}

}  // namespace
}  // namespace sceneglue
