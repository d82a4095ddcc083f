// Strict state_dict loading and saving between torch modules and safetensors.
#pragma once

#include <torch/torch.h>

#include <map>
#include <string>
#include <vector>

#include "storage/safetensors.h"

namespace sceneglue {

// Every parameter and buffer of `module` by its dotted state_dict key.
std::vector<std::pair<std::string, torch::Tensor>> NamedStateTensors(const torch::nn::Module& module);

// Copies every tensor of `file` into `module`. Missing keys, unexpected keys
// and shape mismatches are all collected and reported together in one Error
// naming the file. Floating-point data is converted to each target's dtype.
void LoadStateDictStrict(torch::nn::Module& module, const SafetensorsFile& file);

// The module's state as safetensors records, floating point stored as `float_dtype`.
std::vector<std::pair<std::string, SafeTensor>> StateDictToSafeTensors(const torch::nn::Module& module,
                                                                       DType float_dtype);

}  // namespace sceneglue
