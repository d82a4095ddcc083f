// The inference kernels of the fast engine against the libtorch ops they
// replace: the fused attention (tiles of queries, hand-written softmax), the
// softmax kernel alone, the pointwise maps as one GEMM, LayerNorm in float32.
#include <gtest/gtest.h>

#include <torch/torch.h>

#include <cmath>
#include <vector>

#include "matcher/attention_block.h"
#include "matcher/attention_layout.h"
#include "matcher/attention_softmax.h"
#include "matcher/channel_layer_norm.h"
#include "matcher/fast_math.h"
#include "matcher/float32_gemm.h"
#include "matcher/fused_attention.h"
#include "matcher/inference_engine.h"
#include "matcher/torch_utils.h"

namespace sceneglue {
namespace {

double MaxAbsDifference(const torch::Tensor& a, const torch::Tensor& b) {
  return (a.to(torch::kFloat32) - b.to(torch::kFloat32)).abs().max().item<double>();
}

struct AttentionCase {
  int64_t dim, value_dim, heads, n, m, tile;
};
// Tiles that divide N, that do not, larger than N, of one row; one key; values wider than keys.
const std::vector<AttentionCase> kAttentionCases = {{16, 16, 4, 1000, 700, 256},
                                                    {32, 32, 4, 513, 300, 128},
                                                    {8, 8, 2, 70, 1200, 512},
                                                    {16, 16, 1, 9, 1, 1},
                                                    {16, 24, 2, 100, 90, 33}};

TEST(FusedAttention, EqualsLibtorchInFloat32) {
  torch::NoGradGuard no_grad;
  torch::manual_seed(20);
  for (const AttentionCase& c : kAttentionCases) {
    const torch::Tensor q = torch::randn({1, c.dim, c.heads, c.n}) * 2;
    const torch::Tensor k = torch::randn({1, c.dim, c.heads, c.m}) * 2;
    const torch::Tensor v = torch::randn({1, c.value_dim, c.heads, c.m});
    const torch::Tensor reference = MultiHeadAttentionLibtorch(q, k, v, 0.25);
    const torch::Tensor fused = FusedMultiHeadAttention(q, k, v, 0.25, c.tile);
    ASSERT_EQ(fused.sizes(), reference.sizes());
    EXPECT_LT(MaxAbsDifference(fused, reference), 1e-5) << c.n << " x " << c.m << ", tile " << c.tile;
  }
}

TEST(FusedAttention, Bfloat16StaysWithinBfloat16sOwnError) {
  torch::NoGradGuard no_grad;
  torch::manual_seed(21);
  const torch::Tensor q = torch::randn({1, 32, 4, 900}), k = torch::randn({1, 32, 4, 800});
  const torch::Tensor v = torch::randn({1, 32, 4, 800});
  const double scale = 1.0 / std::sqrt(32.0);
  const torch::Tensor exact = MultiHeadAttentionLibtorch(q, k, v, scale);
  auto bf16 = [](const torch::Tensor& t) { return t.to(torch::kBFloat16); };
  const torch::Tensor fused = FusedMultiHeadAttention(bf16(q), bf16(k), bf16(v), scale, 256);
  const torch::Tensor libtorch = MultiHeadAttentionLibtorch(bf16(q), bf16(k), bf16(v), scale);
  EXPECT_EQ(fused.scalar_type(), torch::kBFloat16);
  const double fused_error = MaxAbsDifference(fused, exact), libtorch_error = MaxAbsDifference(libtorch, exact);
  EXPECT_LT(fused_error, 0.05);
  EXPECT_LE(fused_error, 1.5 * libtorch_error) << "libtorch bf16 error " << libtorch_error;
}

TEST(FusedAttention, MultiHeadAttentionUsesItOnlyWithoutGradients) {
  torch::manual_seed(22);
  const torch::Tensor q = torch::randn({1, 8, 2, 300}, torch::requires_grad());
  const torch::Tensor k = torch::randn({1, 8, 2, 200}), v = torch::randn({1, 8, 2, 200});
  EXPECT_FALSE(FusedAttentionApplies(q, k, v));
  EXPECT_THROW(FusedMultiHeadAttention(q, k, v, 0.3, 64), std::exception);
  const torch::Tensor out = MultiHeadAttention(q, k, v, 0.3, 64);  // falls back: differentiable
  ASSERT_TRUE(out.requires_grad());
  out.sum().backward();
  EXPECT_TRUE(q.grad().defined());
  torch::NoGradGuard no_grad;
  EXPECT_TRUE(FusedAttentionApplies(q, k, v));
  EXPECT_FALSE(FusedAttentionApplies(q.to(torch::kFloat64), k.to(torch::kFloat64), v.to(torch::kFloat64)));
  EXPECT_THROW(FusedMultiHeadAttention(q, k.slice(1, 0, 4), v, 0.3, 64), std::exception);
  EXPECT_THROW(FusedMultiHeadAttention(q, k, v, 0.3, 0), std::exception);
}

// Both directions of the shared cross similarity against two libtorch attentions.
TEST(FusedBidirectionalAttention, EqualsBothDirectionsOfLibtorchInFloat32) {
  torch::NoGradGuard no_grad;
  torch::manual_seed(23);
  for (const AttentionCase& c : kAttentionCases) {
    const torch::Tensor q0 = torch::randn({1, c.dim, c.heads, c.n}) * 2;
    const torch::Tensor k1 = torch::randn({1, c.dim, c.heads, c.m}) * 2;
    const torch::Tensor v0 = torch::randn({1, c.value_dim, c.heads, c.n});
    const torch::Tensor v1 = torch::randn({1, c.value_dim, c.heads, c.m});
    const auto [out0, out1] = FusedBidirectionalAttention(q0, k1, v0, v1, 0.25, c.tile);
    const torch::Tensor reference0 = MultiHeadAttentionLibtorch(q0, k1, v1, 0.25);
    const torch::Tensor reference1 = MultiHeadAttentionLibtorch(k1, q0, v0, 0.25);
    ASSERT_EQ(out0.sizes(), reference0.sizes());
    ASSERT_EQ(out1.sizes(), reference1.sizes());
    EXPECT_LT(MaxAbsDifference(out0, reference0), 1e-5) << c.n << " x " << c.m << ", tile " << c.tile;
    EXPECT_LT(MaxAbsDifference(out1, reference1), 1e-5) << c.n << " x " << c.m << ", tile " << c.tile;
  }
}

// Logits spread over hundreds of nats: the columns whose best row is far below
// the head's best lose their terms to underflow and are recomputed exactly.
TEST(FusedBidirectionalAttention, ColumnsFarBelowTheBestRowAreRecomputed) {
  torch::NoGradGuard no_grad;
  torch::manual_seed(24);
  const torch::Tensor q0 = torch::randn({1, 16, 2, 600}) * 6;
  torch::Tensor k1 = torch::randn({1, 16, 2, 500}) * 6;
  k1.slice(3, 0, 50).mul_(0.02);  // columns with logits near 0, far below the others' best
  const torch::Tensor v0 = torch::randn({1, 16, 2, 600}), v1 = torch::randn({1, 16, 2, 500});
  // Without the recomputation columns 0-49 would be 0/0: their sums are ~e^-500.
  const auto [out0, out1] = FusedBidirectionalAttention(q0, k1, v0, v1, 1.0, 128);
  // Logits of ~500 carry float32 rounding of ~3e-5 in every path.
  EXPECT_LT(MaxAbsDifference(out0, MultiHeadAttentionLibtorch(q0, k1, v1, 1.0)), 2e-4);
  EXPECT_LT(MaxAbsDifference(out1, MultiHeadAttentionLibtorch(k1, q0, v0, 1.0)), 2e-4);
  EXPECT_FALSE(torch::isnan(out1).any().item<bool>());
}

TEST(FusedBidirectionalAttention, Bfloat16StaysWithinBfloat16sOwnError) {
  torch::NoGradGuard no_grad;
  torch::manual_seed(25);
  const torch::Tensor q0 = torch::randn({1, 32, 4, 900}), k1 = torch::randn({1, 32, 4, 800});
  const torch::Tensor v0 = torch::randn({1, 32, 4, 900}), v1 = torch::randn({1, 32, 4, 800});
  const double scale = 1.0 / std::sqrt(32.0);
  auto bf16 = [](const torch::Tensor& t) { return t.to(torch::kBFloat16); };
  const auto [out0, out1] = FusedBidirectionalAttention(bf16(q0), bf16(k1), bf16(v0), bf16(v1), scale, 256);
  EXPECT_EQ(out1.scalar_type(), torch::kBFloat16);
  const torch::Tensor exact1 = MultiHeadAttentionLibtorch(k1, q0, v0, scale);
  const torch::Tensor libtorch1 = MultiHeadAttentionLibtorch(bf16(k1), bf16(q0), bf16(v0), scale);
  const double fused_error = MaxAbsDifference(out1, exact1), libtorch_error = MaxAbsDifference(libtorch1, exact1);
  EXPECT_LT(fused_error, 0.05);
  EXPECT_LE(fused_error, 1.5 * libtorch_error) << "libtorch bf16 error " << libtorch_error;
  EXPECT_LE(MaxAbsDifference(out0, MultiHeadAttentionLibtorch(q0, k1, v1, scale)), 0.05);
}

TEST(FusedBidirectionalAttention, BidirectionalAttentionFallsBackWithGradients) {
  torch::manual_seed(26);
  const torch::Tensor q0 = torch::randn({1, 8, 2, 300}, torch::requires_grad());
  const torch::Tensor k1 = torch::randn({1, 8, 2, 200}), v0 = torch::randn({1, 8, 2, 300});
  const torch::Tensor v1 = torch::randn({1, 8, 2, 200});
  EXPECT_THROW(FusedBidirectionalAttention(q0, k1, v0, v1, 0.3, 64), std::exception);
  const auto [out0, out1] = BidirectionalAttention(q0, k1, v0, v1, 0.3, 0);  // untiled, differentiable
  (out0.sum() + out1.sum()).backward();
  EXPECT_TRUE(q0.grad().defined());
  torch::NoGradGuard no_grad;
  const auto [tiled0, tiled1] = BidirectionalAttention(q0, k1, v0, v1, 0.3, 64);
  EXPECT_LT(MaxAbsDifference(tiled0, out0), 1e-5);
  EXPECT_LT(MaxAbsDifference(tiled1, out1), 1e-5);
  EXPECT_THROW(FusedBidirectionalAttention(q0, k1, v0.slice(3, 0, 100), v1, 0.3, 64), std::exception);
}

TEST(AttentionSoftmax, RowsTimesInverseSumsAreTheSoftmax) {
  torch::manual_seed(23);
  // Large logits (no overflow: the row maximum is subtracted) and a row length that is no multiple of 16.
  const torch::Tensor logits = torch::randn({37, 1001}) * 30 + 500;
  const torch::Tensor expected = torch::softmax(logits * 0.2, 1);
  torch::Tensor rows = logits.clone();
  torch::Tensor inverse = torch::empty({37});
  ExpShiftRowsInPlace(rows.data_ptr<float>(), 37, 1001, 0.2f, inverse.data_ptr<float>(), 2);
  // Logits near 100 after scaling: the rounding of scale * x - scale * max costs ~1e-6.
  EXPECT_LT(MaxAbsDifference(rows * inverse.unsqueeze(1), expected), 1e-5);
  torch::Tensor rows16 = logits.to(torch::kBFloat16);
  const torch::Tensor expected16 = torch::softmax(rows16.to(torch::kFloat32) * 0.2, 1);
  ExpShiftRowsInPlace(reinterpret_cast<uint16_t*>(rows16.data_ptr<at::BFloat16>()), 37, 1001, 0.2f,
                      inverse.data_ptr<float>(), 1);
  const torch::Tensor weights = rows16.to(torch::kFloat32) * inverse.unsqueeze(1);
  EXPECT_LT(((weights - expected16).abs() / expected16.clamp_min(1e-30)).max().item<double>(), 1e-2);
  EXPECT_THROW(ExpShiftRowsInPlace(rows.data_ptr<float>(), 37, 1001, 0.0f, inverse.data_ptr<float>(), 1),
               std::exception);
}

TEST(AttentionSoftmax, Avx512Bf16KernelStoresThePortableKernelsWeights) {
  if (!AttentionSoftmaxHasAvx512Bf16Kernel())
    GTEST_SKIP() << "this CPU has no AVX512-BF16: only the portable kernel runs";
  torch::manual_seed(26);
  // Row lengths around the 16-, 32- and 64-lane steps (masked tails), the
  // engine's 2,048 and 2,050, and a row with one large outlier.
  for (const int64_t cols : {1, 15, 16, 17, 31, 32, 33, 48, 63, 64, 65, 1001, 2048, 2050}) {
    torch::Tensor logits = (torch::randn({9, cols}) * 20 - 3).to(torch::kBFloat16);
    logits[4][cols / 2] = 400.0;
    torch::Tensor fast = logits.clone(), portable = logits.clone();
    torch::Tensor fast_inverse = torch::empty({9}), portable_inverse = torch::empty({9});
    torch::Tensor fast_shifts = torch::empty({9}), portable_shifts = torch::empty({9});
    ExpShiftRowsInPlace(reinterpret_cast<uint16_t*>(fast.data_ptr<at::BFloat16>()), 9, cols, 0.125f,
                        fast_inverse.data_ptr<float>(), 2, fast_shifts.data_ptr<float>());
    ExpShiftRowsInPlacePortable(reinterpret_cast<uint16_t*>(portable.data_ptr<at::BFloat16>()), 9, cols, 0.125f,
                                portable_inverse.data_ptr<float>(), 2, portable_shifts.data_ptr<float>());
    SCOPED_TRACE("cols " + std::to_string(cols));
    EXPECT_TRUE(torch::equal(fast_shifts, portable_shifts));
    // Both round exp(x) to bfloat16 from floats that agree to ~1e-7: at most one bfloat16 step apart.
    const torch::Tensor f = fast.to(torch::kFloat32), p = portable.to(torch::kFloat32);
    EXPECT_LE(((f - p).abs() / p.abs().clamp_min(1e-30)).max().item<double>(), 1.0 / 128);
    EXPECT_GT(f.eq(p).to(torch::kFloat32).mean().item<double>(), 0.99);
    EXPECT_LT(((fast_inverse - portable_inverse).abs() / portable_inverse).max().item<double>(), 1e-5);
    // The weights are the softmax: the largest logit of each row gets weight 1 before normalisation.
    EXPECT_TRUE(torch::allclose(f.amax(1), torch::ones({9})));
  }
}

TEST(AttentionSoftmax, Exp2ForBfloat16IsWithinItsStatedError) {
  // Over the softmax's range (t <= 0) and beyond, the polynomial's 7.5e-5 plus float rounding.
  double worst = 0.0;
  for (int i = 0; i <= 200000; ++i) {
    const double t = -120.0 + i * (130.0 / 200000);
    const double exact = std::exp2(t);
    worst = std::max(worst, std::abs(FastExp2ForBfloat16(static_cast<float>(t)) - exact) / exact);
  }
  EXPECT_LT(worst, 8e-5);
  EXPECT_GT(FastExp2ForBfloat16(-1e9f), 0.0f);  // clamped: a weight stays a normal float
  EXPECT_TRUE(std::isfinite(FastExp2ForBfloat16(1e9f)));
}

TEST(AttentionSoftmax, ScaleRowsEqualsLibtorchsMixedTypeMultiply) {
  torch::manual_seed(27);
  // Strided input and output (a narrowed row block, padded rows), 3 groups of 5 rows of 37 values.
  const torch::Tensor source = torch::randn({3, 9, 40}) * 5;
  const torch::Tensor scales = torch::rand({3, 5, 1}) + 0.01;
  for (const auto type : {torch::kFloat32, torch::kBFloat16}) {
    const torch::Tensor in = source.to(type).narrow(1, 2, 5).narrow(2, 0, 37);
    const torch::Tensor expected = (in * scales).to(type);  // promoted to float32, rounded once
    torch::Tensor padded = torch::zeros({3, 7, 41}, in.options());
    torch::Tensor out = padded.narrow(1, 1, 5).narrow(2, 0, 37);
    const StridedRows in_layout{in.stride(1), in.stride(0)}, out_layout{out.stride(1), out.stride(0)};
    if (type == torch::kBFloat16) {
      ScaleRows(reinterpret_cast<const uint16_t*>(in.data_ptr<at::BFloat16>()), in_layout,
                reinterpret_cast<uint16_t*>(out.data_ptr<at::BFloat16>()), out_layout, 3, 5, 37,
                scales.data_ptr<float>());
    } else {
      ScaleRows(in.data_ptr<float>(), in_layout, out.data_ptr<float>(), out_layout, 3, 5, 37, scales.data_ptr<float>());
    }
    EXPECT_TRUE(torch::equal(out, expected)) << type;
    // Nothing outside the block is written.
    EXPECT_EQ(padded.abs().sum().item<double>(), out.abs().sum().item<double>()) << type;
  }
  float value = 1.0f;
  EXPECT_THROW(ScaleRows(&value, StridedRows{0, 1}, &value, StridedRows{1, 1}, 1, 1, 1, &value), std::exception);
}

TEST(AttentionLayout, TransposeHeadsOfAStridedMapIsThePermutedView) {
  torch::manual_seed(28);
  // Heads x dims over 131 tokens (no multiple of the 64-token blocks nor of
  // the 8 x 8 / 4 x 4 vector blocks), read from a map with padded rows (row
  // stride 140): dims below, beside and at a vector block's multiple.
  for (const auto& [heads, dim] : std::vector<std::pair<int64_t, int64_t>>{{3, 5}, {2, 19}, {4, 64}}) {
    const torch::Tensor padded = torch::randn({heads * dim, 140});
    for (const auto type : {torch::kFloat32, torch::kBFloat16}) {
      const torch::Tensor map = padded.to(type).narrow(1, 0, 131);
      const torch::Tensor expected = map.view({heads, dim, 131}).transpose(1, 2).contiguous();  // [H x N x D]
      for (const int threads : {1, 2}) {
        at::set_num_threads(threads);
        EXPECT_TRUE(torch::equal(HeadMajorRowsOfChannels(map, heads), expected))
            << type << ", " << heads << " x " << dim << ", " << threads << " threads";
      }
    }
  }
  EXPECT_THROW(HeadMajorRowsOfChannels(torch::randn({16, 9}), 3), std::exception);  // 16 channels, 3 heads
  float value = 0.0f;
  EXPECT_THROW(TransposeHeads(&value, 1, 1, &value, 1, 2, 3, 1), std::exception);  // rows overlap
}

// Heads side by side: a token-major [N x C] buffer (the block's messages)
// read as the rows of its [C x N] map.
TEST(AttentionLayout, TransposeHeadsSideBySideIsTheTransposedBuffer) {
  torch::manual_seed(29);
  const int64_t tokens = 131, heads = 3;
  for (const int64_t dim : {5, 19, 64}) {
    const int64_t channels = heads * dim;
    for (const auto type : {torch::kFloat32, torch::kBFloat16}) {
      const torch::Tensor buffer = torch::randn({tokens, channels}).to(type);
      torch::Tensor rows = torch::empty({channels, tokens}, buffer.options());
      for (const int threads : {1, 2}) {
        rows.zero_();
        if (type == torch::kFloat32) {
          TransposeHeads(buffer.data_ptr<float>(), dim, channels, rows.data_ptr<float>(), heads, tokens, dim, threads);
        } else {
          TransposeHeads(reinterpret_cast<const uint16_t*>(buffer.data_ptr<at::BFloat16>()), dim, channels,
                         reinterpret_cast<uint16_t*>(rows.data_ptr<at::BFloat16>()), heads, tokens, dim, threads);
        }
        EXPECT_TRUE(torch::equal(rows, buffer.t())) << type << ", dim " << dim << ", " << threads << " threads";
      }
    }
  }
  float value = 0.0f;
  EXPECT_THROW(TransposeHeads(&value, 4, 10, &value, 3, 2, 4, 1), std::exception);  // 3 heads of 4 in a row of 10
}

// The bidirectional attention's accumulator [G x (D+1) x N] (its last row
// the column sums) normalised and transposed into token-major rows wider
// than D: libtorch's division and transposed copy, to the rounding.
TEST(AttentionLayout, NormalizeColumnsTransposedIsTheDividedTranspose) {
  torch::manual_seed(34);
  const int64_t groups = 3, tokens = 131;
  for (const int64_t dim : {5, 19, 64}) {
    torch::Tensor acc = torch::randn({groups, dim + 1, tokens});
    acc.select(1, dim).uniform_(0.5, 3.0);                                                           // column sums
    const torch::Tensor expected = (acc.narrow(1, 0, dim) / acc.narrow(1, dim, 1)).transpose(1, 2);  // [G x N x D]
    const int64_t row_stride = dim + 7;  // rows of a wider buffer (the block's token-major messages)
    for (const auto type : {torch::kFloat32, torch::kBFloat16}) {
      for (const int threads : {1, 2}) {
        torch::Tensor buffer = torch::zeros({groups, tokens, row_stride}, type);
        if (type == torch::kFloat32) {
          NormalizeColumnsTransposed(acc.data_ptr<float>(), groups, dim, tokens, buffer.data_ptr<float>(),
                                     tokens * row_stride, row_stride, threads);
        } else {
          NormalizeColumnsTransposed(acc.data_ptr<float>(), groups, dim, tokens,
                                     reinterpret_cast<uint16_t*>(buffer.data_ptr<at::BFloat16>()), tokens * row_stride,
                                     row_stride, threads);
        }
        SCOPED_TRACE(std::to_string(dim) + " dims, " + std::to_string(threads) + " threads");
        EXPECT_TRUE(torch::equal(buffer.narrow(2, 0, dim), expected.to(type))) << type;
        EXPECT_EQ(buffer.narrow(2, dim, 7).to(torch::kFloat32).abs().sum().item<float>(), 0.0f);  // padding untouched
      }
    }
  }
  float value = 1.0f;
  EXPECT_THROW(NormalizeColumnsTransposed(&value, 1, 4, 1, &value, 4, 3, 1), std::exception);  // rows of 4 in 3
}

TEST(FusedAttention, HeadMajorIntoStridedOutputsEqualsTheLayoutApi) {
  torch::NoGradGuard no_grad;
  torch::manual_seed(29);
  const int64_t heads = 2, dim = 8, n0 = 300, n1 = 260;
  const torch::Tensor q0 = torch::randn({1, dim, heads, n0}), k1 = torch::randn({1, dim, heads, n1});
  const torch::Tensor v0 = torch::randn({1, dim, heads, n0}), v1 = torch::randn({1, dim, heads, n1});
  const double scale = 0.3;
  auto rows = [](const torch::Tensor& x) {  // [B x D x H x N] -> [H x N x D]
    return x[0].permute({1, 2, 0}).contiguous();
  };
  auto columns = [](const torch::Tensor& x) { return x[0].permute({1, 0, 2}).contiguous(); };  // [H x D x N]
  // Outputs written token-major [N x H x D] (strides D, H*D, 1), as the block's message buffer.
  torch::Tensor self0 = torch::empty({n0, heads, dim}), cross0 = torch::empty({n0, heads, dim});
  torch::Tensor cross1 = torch::empty({n1, heads, dim});
  FusedAttentionHeadMajorInto(rows(q0), columns(q0), rows(v0), scale, 128, self0.transpose(0, 1));
  FusedBidirectionalAttentionHeadMajorInto(rows(q0), columns(k1), rows(v0), rows(v1), scale, 128,
                                           cross0.transpose(0, 1), cross1.transpose(0, 1));
  auto as_layout = [&](const torch::Tensor& token_major) {  // [N x H x D] -> [1 x D x H x N]
    return token_major.permute({2, 1, 0}).unsqueeze(0);
  };
  EXPECT_LT(MaxAbsDifference(as_layout(self0), FusedMultiHeadAttention(q0, q0, v0, scale, 128)), 1e-6);
  const auto [expected0, expected1] = FusedBidirectionalAttention(q0, k1, v0, v1, scale, 128);
  EXPECT_LT(MaxAbsDifference(as_layout(cross0), expected0), 1e-6);
  EXPECT_LT(MaxAbsDifference(as_layout(cross1), expected1), 1e-6);
  EXPECT_LT(MaxAbsDifference(as_layout(cross1), MultiHeadAttentionLibtorch(k1, q0, v0, scale)), 1e-5);
  const torch::Tensor strided_rows = torch::empty({heads, dim, n0}).transpose(1, 2);  // [H x N x D], last stride N
  EXPECT_THROW(FusedAttentionHeadMajorInto(rows(q0), columns(q0), rows(v0), scale, 128, strided_rows),
               std::exception);  // the output's rows must be contiguous
}

TEST(PointwiseMaps, OneGemmEqualsTheConvolution) {
  torch::manual_seed(24);
  torch::nn::Sequential mlp(PointwiseConv(12, 20), TransLN(20), torch::nn::GELU(), PointwiseConv(20, 6));
  const torch::Tensor x = torch::randn({2, 12, 50});
  const torch::Tensor with_graph = mlp->forward(x);  // gradients recorded: convolutions, LayerNorm in autograd
  auto conv = mlp->ptr<torch::nn::Conv1dImpl>(0);
  const torch::Tensor conv_out = conv->forward(x);
  torch::NoGradGuard no_grad;
  EXPECT_LT(MaxAbsDifference(ApplyPointwise(conv, x), conv_out), 1e-5);
  EXPECT_LT(MaxAbsDifference(ApplySequential(mlp, x), with_graph), 1e-5);
  const torch::Tensor normalized = mlp->ptr<TransLNImpl>(1)->forward(conv_out);  // inference: float32, contiguous
  EXPECT_TRUE(normalized.is_contiguous());
  mlp->to(torch::kBFloat16);  // a bf16 model: LayerNorm still in float32, output in bf16
  const torch::Tensor bf16_out = ApplySequential(mlp, x.to(torch::kBFloat16));
  EXPECT_EQ(bf16_out.scalar_type(), torch::kBFloat16);
  EXPECT_LT(MaxAbsDifference(bf16_out, with_graph), 0.1);
  EXPECT_THROW(ApplyPointwise(conv, torch::randn({1, 11, 5})), std::exception);
}

TEST(ChannelLayerNorm, EqualsLayerNormOverTransposedTokens) {
  torch::manual_seed(25);
  // Token counts around the kernel's 256-token blocks; an offset mean, as after a residual sum.
  for (const int64_t tokens : {1, 255, 257, 700}) {
    const int64_t channels = 48;
    const torch::Tensor x = torch::randn({channels, tokens}) * 3 + 5;
    const torch::Tensor gamma = torch::randn({channels}), beta = torch::randn({channels});
    const torch::Tensor expected = torch::layer_norm(x.t(), {channels}, gamma, beta, 1e-5).t();
    torch::Tensor out = torch::empty_like(x);
    ChannelLayerNorm(x.data_ptr<float>(), out.data_ptr<float>(), channels, tokens, gamma.data_ptr<float>(),
                     beta.data_ptr<float>(), 1e-5f, 2);
    EXPECT_LT(MaxAbsDifference(out, expected), 1e-4) << tokens << " tokens";
    const torch::Tensor x16 = x.to(torch::kBFloat16);
    const torch::Tensor expected16 = torch::layer_norm(x16.to(torch::kFloat32).t(), {channels}, gamma, beta, 1e-5).t();
    torch::Tensor out16 = torch::empty_like(x16);
    ChannelLayerNorm(reinterpret_cast<const uint16_t*>(x16.data_ptr<at::BFloat16>()),
                     reinterpret_cast<uint16_t*>(out16.data_ptr<at::BFloat16>()), channels, tokens,
                     gamma.data_ptr<float>(), beta.data_ptr<float>(), 1e-5f, 1);
    // Only the output's rounding to bf16 differs: 2^-8 relative.
    EXPECT_LT(((out16.to(torch::kFloat32) - expected16).abs() / (expected16.abs() + 1e-3)).max().item<double>(), 8e-3);
  }
  float value = 1.0f, gamma = 1.0f, beta = 0.0f;
  EXPECT_THROW(ChannelLayerNorm(&value, &value, 1, 1, &gamma, &beta, 0.0f, 1), std::exception);
}

TEST(ChannelLayerNorm, FoldsTheInputBiasAndTheGelu) {
  torch::manual_seed(30);
  const int64_t channels = 40, tokens = 300;
  // Values from -8 to 8 after normalisation: GELU's tails, where 1 + erf would cancel.
  const torch::Tensor x = torch::randn({channels, tokens}) * 2 + 1;
  const torch::Tensor input_bias = torch::randn({channels}), gamma = torch::randn({channels}) * 3;
  const torch::Tensor beta = torch::randn({channels});
  const torch::Tensor normalized =
      torch::layer_norm((x + input_bias.unsqueeze(1)).t(), {channels}, gamma, beta, 1e-5).t();
  const torch::Tensor expected = torch::gelu(normalized);
  torch::Tensor out = torch::empty_like(x);
  ChannelLayerNorm(x.data_ptr<float>(), out.data_ptr<float>(), channels, tokens, gamma.data_ptr<float>(),
                   beta.data_ptr<float>(), 1e-5f, 2, ChannelLayerNormFusion{input_bias.data_ptr<float>(), true});
  EXPECT_LT(MaxAbsDifference(out, expected), 2e-5);  // A&S 7.1.26 (1.5e-7) times |x| <= 10, plus the statistics
  const torch::Tensor negative = expected < -1e-3;   // the lower tail keeps its relative accuracy
  EXPECT_LT(((out - expected).abs() / expected.abs()).masked_select(negative).max().item<double>(), 1e-3);
  // Without the GELU: the bias alone.
  ChannelLayerNorm(x.data_ptr<float>(), out.data_ptr<float>(), channels, tokens, gamma.data_ptr<float>(),
                   beta.data_ptr<float>(), 1e-5f, 1, ChannelLayerNormFusion{input_bias.data_ptr<float>(), false});
  EXPECT_LT(MaxAbsDifference(out, normalized), 1e-4);
}

// bfloat16 storage: each output is the float32 GELU(LayerNorm) rounded to
// bfloat16, or its neighbour.
TEST(ChannelLayerNorm, BfloatGeluRowsAreTheFloatResultRounded) {
  torch::manual_seed(33);
  const int64_t channels = 48, tokens = 301;  // a tail of 13 tokens after the 16-token steps
  const torch::Tensor x = (torch::randn({channels, tokens}) * 2 + 1).to(torch::kBFloat16);
  const torch::Tensor input_bias = torch::randn({channels}), gamma = torch::randn({channels}) * 3;
  const torch::Tensor beta = torch::randn({channels});
  const torch::Tensor normalized =
      torch::layer_norm((x.to(torch::kFloat32) + input_bias.unsqueeze(1)).t(), {channels}, gamma, beta, 1e-5).t();
  const torch::Tensor expected = torch::gelu(normalized);  // float32
  torch::Tensor out = torch::empty_like(x);
  ChannelLayerNorm(reinterpret_cast<const uint16_t*>(x.data_ptr<at::BFloat16>()),
                   reinterpret_cast<uint16_t*>(out.data_ptr<at::BFloat16>()), channels, tokens, gamma.data_ptr<float>(),
                   beta.data_ptr<float>(), 1e-5f, 2, ChannelLayerNormFusion{input_bias.data_ptr<float>(), true});
  const torch::Tensor got = out.to(torch::kFloat32), rounded = expected.to(torch::kBFloat16).to(torch::kFloat32);
  // One bfloat16 step is 2^-7 of the value; near zero the statistics' float rounding dominates.
  const torch::Tensor error = (got - expected).abs();
  EXPECT_TRUE((error <= expected.abs() / 128 + 1e-5).all().item<bool>()) << "worst " << error.max().item<double>();
  EXPECT_GT(got.eq(rounded).to(torch::kFloat32).mean().item<double>(), 0.97);
  EXPECT_TRUE(torch::isfinite(got).all().item<bool>());
}

TEST(AttentionLayout, AddResidualAddsTheStridedDeltaAndTheBias) {
  torch::manual_seed(31);
  const torch::Tensor x = torch::randn({6, 50}), bias = torch::randn({6});
  const torch::Tensor delta_full = torch::randn({6, 80});
  const torch::Tensor delta = delta_full.narrow(1, 20, 50);  // row stride 80
  for (const auto type : {torch::kFloat32, torch::kBFloat16}) {
    const torch::Tensor d = delta_full.to(type).narrow(1, 20, 50);
    const torch::Tensor expected = x + (d.to(torch::kFloat32) + bias.unsqueeze(1));
    for (const int threads : {1, 2}) {
      torch::Tensor out = torch::empty_like(x);
      if (type == torch::kBFloat16) {
        AddResidual(x.data_ptr<float>(), reinterpret_cast<const uint16_t*>(d.data_ptr<at::BFloat16>()), 80,
                    bias.data_ptr<float>(), out.data_ptr<float>(), 6, 50, threads);
      } else {
        AddResidual(x.data_ptr<float>(), d.data_ptr<float>(), 80, bias.data_ptr<float>(), out.data_ptr<float>(), 6, 50,
                    threads);
      }
      EXPECT_TRUE(torch::equal(out, expected)) << type << ", " << threads << " threads";
    }
  }
  EXPECT_THROW(AddResidual(x.data_ptr<float>(), delta.data_ptr<float>(), 10, bias.data_ptr<float>(),
                           x.data_ptr<float>(), 6, 50, 1),
               std::exception);  // row stride below the tokens
}

TEST(AttentionLayout, ConvertRowsToBfloat16RoundsAsLibtorchIntoStridedRows) {
  torch::manual_seed(32);
  // Values with every rounding case (ties included: bit patterns with the low half 0x8000), 37 columns (no
  // multiple of a vector) read from rows of 40 and written into rows of 45.
  torch::Tensor in = torch::randn({7, 40}) * 100;
  in.view(torch::kInt32).narrow(1, 0, 8).bitwise_and_(static_cast<int32_t>(0xFFFF0000)).bitwise_or_(0x8000);
  for (const int threads : {1, 2}) {
    torch::Tensor out = torch::zeros({7, 45}, torch::kBFloat16);
    ConvertRowsToBfloat16(in.data_ptr<float>(), 40, reinterpret_cast<uint16_t*>(out.data_ptr<at::BFloat16>()), 45, 7,
                          37, threads);
    EXPECT_TRUE(torch::equal(out.narrow(1, 0, 37), in.narrow(1, 0, 37).to(torch::kBFloat16))) << threads << " threads";
    EXPECT_EQ(out.narrow(1, 37, 8).abs().sum().item<float>(), 0.0f);  // nothing beyond the columns
  }
  float value = 0.0f;
  uint16_t bits = 0;
  EXPECT_THROW(ConvertRowsToBfloat16(&value, 1, &bits, 1, 1, 2, 1), std::exception);  // rows of 2 in strides of 1
}

// oneDNN's sgemm as the fast engine calls it: every transpose, row strides
// wider than the rows (the coupling matrix's N + 1, a slice of stacked
// descriptors), alpha and beta; against libtorch's float32 matmul.
TEST(Float32Gemm, EqualsLibtorchForEveryTransposeAndStride) {
  torch::manual_seed(11);
  const int64_t m = 37, n = 53, k = 70, pad = 3;
  for (const bool ta : {false, true}) {
    for (const bool tb : {false, true}) {
      const torch::Tensor a_stored = torch::randn({ta ? k : m, (ta ? m : k) + pad});
      const torch::Tensor b_stored = torch::randn({tb ? n : k, (tb ? k : n) + pad});
      const torch::Tensor a = a_stored.narrow(1, 0, ta ? m : k), b = b_stored.narrow(1, 0, tb ? k : n);
      torch::Tensor c_stored = torch::randn({m, n + pad});
      const torch::Tensor c0 = c_stored.narrow(1, 0, n).clone();
      const torch::Tensor padding = c_stored.narrow(1, n, pad).clone();
      const float alpha = 0.25f, beta = -1.5f;
      GemmFloat32(ta ? GemmTranspose::kYes : GemmTranspose::kNo, tb ? GemmTranspose::kYes : GemmTranspose::kNo, m, n, k,
                  alpha, a_stored.data_ptr<float>(), a_stored.size(1), b_stored.data_ptr<float>(), b_stored.size(1),
                  beta, c_stored.data_ptr<float>(), c_stored.size(1));
      const torch::Tensor expected = alpha * torch::matmul(ta ? a.t() : a, tb ? b.t() : b) + beta * c0;
      SCOPED_TRACE(std::string(ta ? "a transposed" : "a") + ", " + (tb ? "b transposed" : "b"));
      EXPECT_LT((c_stored.narrow(1, 0, n) - expected).abs().max().item<double>(), 1e-4);
      // The padding columns of c are not written.
      EXPECT_TRUE(torch::equal(c_stored.narrow(1, n, pad), padding));
    }
  }
  float value = 0.0f;
  EXPECT_THROW(
      GemmFloat32(GemmTranspose::kNo, GemmTranspose::kNo, 2, 2, 2, 1.0f, &value, 1, &value, 2, 0.0f, &value, 2),
      std::exception);  // lda < k
}

TEST(InferenceEngineNames, ParseAndRejectWithTheChoices) {
  EXPECT_EQ(ParseInferenceEngine("fast"), InferenceEngine::kFast);
  EXPECT_EQ(ParseInferenceEngine("reference"), InferenceEngine::kReference);
  try {
    ParseInferenceEngine("turbo", "match: --engine");
    FAIL() << "no exception";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("match: --engine must be fast or reference, got 'turbo'"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(InferenceEngineNames().size(), 2u);
}

}  // namespace
}  // namespace sceneglue
