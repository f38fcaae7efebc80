#pragma once
// Architecture of a planner network: which head, which backbone, and the sizes. Stored inside
// every model file so that `--model FILE` alone rebuilds the network.
#include <cstdint>
#include <string>

#include "saga/core/anchor_lattice.hpp"
#include "saga/core/config.hpp"
#include "saga/core/decode.hpp"

namespace saga::model {

enum class Arch { kSaga, kSagaNoPpe, kYopo };
enum class BackboneKind { kCompact, kResNet14, kResNet18 };

std::string to_string(Arch a);      // "saga", "saga-noppe", "yopo"
std::string to_string(BackboneKind b);  // "compact", "resnet14", "resnet18"
Arch parse_arch(const std::string& s);  // throws saga::Error listing the choices
BackboneKind parse_backbone(const std::string& s);

struct ModelConfig {
  Arch arch = Arch::kSaga;
  BackboneKind backbone = BackboneKind::kCompact;
  int input_height = 96;     // px, depth image rows
  int input_width = 160;     // px
  int hidden_dim = 256;      // C_h of the paper
  int heads = 8;             // attention heads (hidden_dim must divide by it)
  int modulation_hidden = 128;  // width of the goal-aware modulation MLP
  int yopo_feature_dim = 64;    // YOPO: 1x1 projection of the backbone features
  int yopo_hidden = 256;        // YOPO: width of the 1x1 conv MLP
  double max_depth_m = 20.0;    // depth normalisation: d / max_depth, no return -> 1
  double goal_scale_m = 10.0;   // observation: g / max(|g|, goal_scale)
  LatticeConfig lattice;
  MotionLimits limits;          // the training speed's decoding scale
  std::uint64_t seed = 0;       // initialisation seed

  bool use_attention() const { return arch != Arch::kYopo; }
  bool use_ppe() const { return arch == Arch::kSaga; }
  void validate() const;
  std::string to_yaml() const;
  static ModelConfig from_yaml(const std::string& text, const std::string& source);
};

// Reads the `model` section (plus lattice and limits) of a configuration.
ModelConfig read_model_config(const Config& config);

}  // namespace saga::model
