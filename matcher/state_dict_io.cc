#include "matcher/state_dict_io.h"

#include <set>
#include <sstream>

#include "matcher/torch_utils.h"
#include "util/error.h"

namespace sceneglue {
namespace {

std::string ShapeText(const std::vector<int64_t>& shape) {
  std::ostringstream out;
  out << "[";
  for (size_t i = 0; i < shape.size(); ++i) out << (i ? "," : "") << shape[i];
  out << "]";
  return out.str();
}

}  // namespace

std::vector<std::pair<std::string, torch::Tensor>> NamedStateTensors(const torch::nn::Module& module) {
  std::vector<std::pair<std::string, torch::Tensor>> out;
  for (const auto& item : module.named_parameters(/*recurse=*/true)) out.emplace_back(item.key(), item.value());
  for (const auto& item : module.named_buffers(/*recurse=*/true)) out.emplace_back(item.key(), item.value());
  return out;
}

void LoadStateDictStrict(torch::nn::Module& module, const SafetensorsFile& file) {
  const auto targets = NamedStateTensors(module);
  std::vector<std::string> missing, mismatched;
  std::set<std::string> expected;
  for (const auto& [name, target] : targets) {
    expected.insert(name);
    if (!file.Has(name)) {
      missing.push_back(name);
      continue;
    }
    const SafeTensor& source = file.Get(name);
    const std::vector<int64_t> target_shape(target.sizes().begin(), target.sizes().end());
    if (source.shape != target_shape) {
      mismatched.push_back(name + " (file " + ShapeText(source.shape) + ", model " + ShapeText(target_shape) + ")");
    }
  }
  std::vector<std::string> unexpected;
  for (const std::string& name : file.Names()) {
    if (expected.count(name) == 0) unexpected.push_back(name);
  }
  if (!missing.empty() || !unexpected.empty() || !mismatched.empty()) {
    std::ostringstream message;
    message << file.Source() << ": weights do not fit the model:";
    auto list = [&](const char* what, const std::vector<std::string>& names) {
      if (names.empty()) return;
      message << " " << names.size() << " " << what << " [";
      for (size_t i = 0; i < names.size(); ++i) message << (i ? ", " : "") << names[i];
      message << "];";
    };
    list("missing keys", missing);
    list("unexpected keys", unexpected);
    list("shape mismatches", mismatched);
    throw Error(message.str());
  }
  torch::NoGradGuard no_grad;
  for (const auto& [name, target] : targets) {
    const SafeTensor& source = file.Get(name);
    const torch::Tensor value = ToTorch(source);
    SG_CHECK(value.is_floating_point() == target.is_floating_point(), file.Source(), ": tensor '", name, "' is ",
             DTypeName(source.dtype), " but the model holds ", target.scalar_type());
    // A NaN or Inf weight makes every score NaN: zero matches and exit 0. Refuse it here.
    if (value.is_floating_point() && value.numel() > 0) {
      const torch::Tensor finite = torch::isfinite(value.to(torch::kFloat32));
      if (!finite.all().item<bool>()) {
        const int64_t index = (~finite).flatten().nonzero()[0].item<int64_t>();
        SG_THROW(file.Source(), ": tensor '", name, "' holds a non-finite value (",
                 value.flatten()[index].item<float>(), ") at flat index ", index);
      }
    }
    torch::Tensor mutable_target = target;
    mutable_target.copy_(value);
  }
}

std::vector<std::pair<std::string, SafeTensor>> StateDictToSafeTensors(const torch::nn::Module& module,
                                                                       DType float_dtype) {
  std::vector<std::pair<std::string, SafeTensor>> out;
  for (const auto& [name, tensor] : NamedStateTensors(module)) {
    out.emplace_back(name, FromTorch(tensor, tensor.is_floating_point() ? float_dtype : DType::kI64));
  }
  return out;
}

}  // namespace sceneglue
