#include "saga/model/model_config.hpp"

#include <yaml-cpp/yaml.h>

#include "saga/core/error.hpp"

namespace saga::model {

std::string to_string(Arch a) {
  switch (a) {
    case Arch::kSaga: return "saga";
    case Arch::kSagaNoPpe: return "saga-noppe";
    case Arch::kYopo: return "yopo";
  }
  return "?";
}

std::string to_string(BackboneKind b) {
  switch (b) {
    case BackboneKind::kCompact: return "compact";
    case BackboneKind::kResNet14: return "resnet14";
    case BackboneKind::kResNet18: return "resnet18";
  }
  return "?";
}

Arch parse_arch(const std::string& s) {
  if (s == "saga") return Arch::kSaga;
  if (s == "saga-noppe") return Arch::kSagaNoPpe;
  if (s == "yopo") return Arch::kYopo;
  throw error("unknown architecture '", s, "' (expected saga, saga-noppe or yopo)");
}

BackboneKind parse_backbone(const std::string& s) {
  if (s == "compact") return BackboneKind::kCompact;
  if (s == "resnet14") return BackboneKind::kResNet14;
  if (s == "resnet18") return BackboneKind::kResNet18;
  throw error("unknown backbone '", s, "' (expected compact, resnet14 or resnet18)");
}

void ModelConfig::validate() const {
  lattice.validate();
  limits.validate();
  if (input_height < 8 || input_width < 8 || input_height > 4096 || input_width > 4096)
    throw error("model input must be between 8x8 and 4096x4096 pixels, got ", input_width, "x", input_height);
  if (hidden_dim < 1 || heads < 1 || hidden_dim % heads != 0)
    throw error("model hidden_dim (", hidden_dim, ") must be a positive multiple of heads (", heads, ")");
  if (modulation_hidden < 1 || yopo_feature_dim < 1 || yopo_hidden < 1)
    throw error("model layer widths must be >= 1");
  if (!(max_depth_m > 0.0) || !(goal_scale_m > 0.0)) throw error("model max_depth_m and goal_scale_m must be > 0");
}

std::string ModelConfig::to_yaml() const {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap;
  out << YAML::Key << "model" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "arch" << YAML::Value << to_string(arch);
  out << YAML::Key << "backbone" << YAML::Value << to_string(backbone);
  out << YAML::Key << "input_height" << YAML::Value << input_height;
  out << YAML::Key << "input_width" << YAML::Value << input_width;
  out << YAML::Key << "hidden_dim" << YAML::Value << hidden_dim;
  out << YAML::Key << "heads" << YAML::Value << heads;
  out << YAML::Key << "modulation_hidden" << YAML::Value << modulation_hidden;
  out << YAML::Key << "yopo_feature_dim" << YAML::Value << yopo_feature_dim;
  out << YAML::Key << "yopo_hidden" << YAML::Value << yopo_hidden;
  out << YAML::Key << "max_depth_m" << YAML::Value << max_depth_m;
  out << YAML::Key << "goal_scale_m" << YAML::Value << goal_scale_m;
  out << YAML::Key << "seed" << YAML::Value << seed;
  out << YAML::EndMap;
  out << YAML::Key << "lattice" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "rows" << YAML::Value << lattice.rows << YAML::Key << "cols" << YAML::Value << lattice.cols;
  out << YAML::Key << "yaw_span_deg" << YAML::Value << lattice.yaw_span_deg;
  out << YAML::Key << "pitch_span_deg" << YAML::Value << lattice.pitch_span_deg;
  out << YAML::Key << "refine_yaw_deg" << YAML::Value << lattice.refine_yaw_deg;
  out << YAML::Key << "refine_pitch_deg" << YAML::Value << lattice.refine_pitch_deg;
  out << YAML::Key << "radius_m" << YAML::Value << lattice.radius_m;
  out << YAML::EndMap;
  out << YAML::Key << "limits" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "max_speed_mps" << YAML::Value << limits.max_speed_mps;
  out << YAML::Key << "max_accel_mps2" << YAML::Value << limits.max_accel_mps2;
  out << YAML::EndMap << YAML::EndMap;
  return out.c_str();
}

ModelConfig read_model_config(const Config& config) {
  ModelConfig m;
  std::string arch = to_string(m.arch), backbone = to_string(m.backbone);
  SectionReader(config.section("model"), config.source() + ": model")
      .field("arch", arch)
      .field("backbone", backbone)
      .field("input_height", m.input_height)
      .field("input_width", m.input_width)
      .field("hidden_dim", m.hidden_dim)
      .field("heads", m.heads)
      .field("modulation_hidden", m.modulation_hidden)
      .field("yopo_feature_dim", m.yopo_feature_dim)
      .field("yopo_hidden", m.yopo_hidden)
      .field("max_depth_m", m.max_depth_m)
      .field("goal_scale_m", m.goal_scale_m)
      .field("seed", m.seed)
      .finish();
  m.arch = parse_arch(arch);
  m.backbone = parse_backbone(backbone);
  m.lattice = read_lattice(config);
  m.limits = read_motion_limits(config);
  m.validate();
  return m;
}

ModelConfig ModelConfig::from_yaml(const std::string& text, const std::string& source) {
  return read_model_config(Config::from_string(text, source));
}

}  // namespace saga::model
