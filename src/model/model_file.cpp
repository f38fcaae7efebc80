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

namespace {
std::string first_line(const std::string& s) { return s.substr(0, s.find('\n')); }
}  // namespace

void load_weights_checked(PlannerNet& net, torch::serialize::InputArchive& archive, const std::string& what) {
  std::vector<std::pair<std::string, std::vector<int64_t>>> shapes;
  for (const auto& p : net->named_parameters()) shapes.emplace_back(p.key(), p.value().sizes().vec());
  for (const auto& b : net->named_buffers()) shapes.emplace_back(b.key(), b.value().sizes().vec());
  try {
    net->load(archive);
  } catch (const c10::Error& e) {
    throw error(what, ": weights do not match the architecture: ", e.what_without_backtrace());
  } catch (const std::exception& e) {
    throw error(what, ": weights do not match the architecture: ", first_line(e.what()));
  }
  size_t i = 0;
  const auto check = [&](const std::string& name, const torch::Tensor& t) {
    const auto& want = shapes.at(i++);
    if (name != want.first || t.sizes().vec() != want.second)
      throw error(what, ": tensor '", name, "' has shape ", t.sizes(), ", the architecture needs ",
                  c10::IntArrayRef(want.second));
    if (t.is_floating_point() && !torch::isfinite(t).all().item<bool>())
      throw error(what, ": tensor '", name, "' holds NaN or inf (a diverged or corrupted training run)");
  };
  for (const auto& p : net->named_parameters()) check(p.key(), p.value());
  for (const auto& b : net->named_buffers()) check(b.key(), b.value());
}

namespace {

LoadedModel load_model_from(const std::string& path, const std::string& make_hint) {
  if (!std::filesystem::exists(path))
    throw error("model file '", path, "' does not exist", make_hint.empty() ? "" : "; make one with: ", make_hint);
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(path);
  } catch (const c10::Error& e) {
    throw error("model file '", path, "' is not a readable LibTorch archive (truncated or foreign file?): ",
                e.what_without_backtrace());
  } catch (const std::exception& e) {  // TorchScript's own parse errors are not c10::Error
    throw error("model file '", path, "' is not a readable LibTorch archive (corrupt code section?): ",
                first_line(e.what()));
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
  torch::serialize::InputArchive weights;
  if (!archive.try_read("weights", weights)) throw error("model file '", path, "' has no weights");
  load_weights_checked(out.net, weights, "model file '" + path + "'");
  out.net->eval();
  return out;
}

}  // namespace

LoadedModel load_model(const std::string& path, const std::string& make_hint) {
  // Whatever LibTorch throws on a damaged archive ends as a saga::Error naming the file.
  try {
    return load_model_from(path, make_hint);
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw error("model file '", path, "' is damaged: ", first_line(e.what()));
  }
}

}  // namespace saga::model
