#include "saga/model/model_file.hpp"

#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "saga/core/error.hpp"

namespace saga::model {

void save_model(PlannerNet& net, const std::string& path, const std::string& metadata_yaml) {
  const std::filesystem::path target(path);
  if (target.has_parent_path() && !std::filesystem::exists(target.parent_path()))
    throw error("cannot write model '", path, "': folder '", target.parent_path().string(), "' does not exist");
  torch::serialize::OutputArchive archive;
  archive.write("saga_format", c10::IValue(std::string("saga-model")));
  archive.write("saga_version", c10::IValue(static_cast<int64_t>(kModelFormatVersion)));
  archive.write("saga_config", c10::IValue(net->config().to_yaml()));
  archive.write("saga_metadata", c10::IValue(metadata_yaml));
  torch::serialize::OutputArchive weights;
  net->save(weights);
  archive.write("weights", weights);
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  try {
    archive.save_to(tmp);
  } catch (const c10::Error& e) {
    std::remove(tmp.c_str());
    throw error("cannot write model '", path, "': ", e.what_without_backtrace());
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw error("cannot move '", tmp, "' to '", path, "'");
  }
}

LoadedModel load_model(const std::string& path, const std::string& make_hint) {
  if (!std::filesystem::exists(path))
    throw error("model file '", path, "' does not exist", make_hint.empty() ? "" : "; make one with: ", make_hint);
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(path);
  } catch (const c10::Error& e) {
    throw error("model file '", path, "' is not a readable LibTorch archive (truncated or foreign file?): ",
                e.what_without_backtrace());
  }
  c10::IValue format, version, config, metadata;
  if (!archive.try_read("saga_format", format) || !format.isString() || format.toStringRef() != "saga-model")
    throw error("model file '", path, "' is a LibTorch archive but not a saga model");
  if (!archive.try_read("saga_version", version) || !version.isInt() || version.toInt() != kModelFormatVersion)
    throw error("model file '", path, "' has format version ", version.isInt() ? version.toInt() : -1,
                ", this build reads version ", kModelFormatVersion);
  if (!archive.try_read("saga_config", config) || !config.isString())
    throw error("model file '", path, "' has no architecture config");
  LoadedModel out;
  if (archive.try_read("saga_metadata", metadata) && metadata.isString()) out.metadata_yaml = metadata.toStringRef();
  ModelConfig mc;
  try {
    mc = ModelConfig::from_yaml(config.toStringRef(), path + " (embedded config)");
  } catch (const Error& e) {
    throw error("model file '", path, "': ", e.what());
  }
  out.net = PlannerNet(mc);
  try {
    torch::serialize::InputArchive weights;
    archive.read("weights", weights);
    out.net->load(weights);
  } catch (const c10::Error& e) {
    throw error("model file '", path, "': weights do not match the architecture: ", e.what_without_backtrace());
  }
  out.net->eval();
  return out;
}

}  // namespace saga::model
