#include "saga/model/model_file.hpp"

#include <unistd.h>

#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "saga/core/error.hpp"
#include "saga/core/file_io.hpp"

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
  // Serialised in memory (a model is a few MB), then written by the one atomic writer.
  std::ostringstream bytes;
  try {
    archive.save_to(bytes);
  } catch (const c10::Error& e) {
    throw error("cannot write model '", path, "': ", e.what_without_backtrace());
  }
  write_file_atomically(path, bytes.str());
}

namespace {
std::string first_line(const std::string& s) { return s.substr(0, s.find('\n')); }

std::uint32_t le(const std::string& b, size_t at, int bytes) {
  std::uint32_t v = 0;
  for (int k = bytes - 1; k >= 0; --k) v = (v << 8) | static_cast<unsigned char>(b[at + static_cast<size_t>(k)]);
  return v;
}
}  // namespace

void check_archive_integrity(const std::string& path, const std::string& what) {
  const std::string b = read_file(path, what);
  const auto bad = [&](const std::string& why) { return error(what, " '", path, "' is damaged: ", why); };
  // The end-of-central-directory record: the last 22 bytes, or before a comment of up to 64 KiB.
  size_t eocd = std::string::npos;
  for (size_t back = 22; back <= std::min(b.size(), size_t{22 + 65535}); ++back)
    if (le(b, b.size() - back, 4) == 0x06054b50u) {
      eocd = b.size() - back;
      break;
    }
  if (eocd == std::string::npos) throw bad("no ZIP end record (truncated, or not a LibTorch archive)");
  const std::uint32_t entries = le(b, eocd + 10, 2), cd_size = le(b, eocd + 12, 4), cd_offset = le(b, eocd + 16, 4);
  if (entries == 0xffffu || cd_size == 0xffffffffu || cd_offset == 0xffffffffu) return;  // ZIP64: left to LibTorch
  if (static_cast<std::uint64_t>(cd_offset) + cd_size > eocd) throw bad("the ZIP directory lies outside the file");
  size_t at = cd_offset;
  for (std::uint32_t e = 0; e < entries; ++e) {
    if (at + 46 > eocd || le(b, at, 4) != 0x02014b50u) throw bad("ZIP directory entry " + std::to_string(e) + " is corrupt");
    const std::uint32_t method = le(b, at + 10, 2), crc = le(b, at + 16, 4), size = le(b, at + 20, 4);
    const std::uint32_t name_len = le(b, at + 28, 2), extra_len = le(b, at + 30, 2), comment_len = le(b, at + 32, 2);
    const std::uint32_t local = le(b, at + 42, 4);
    if (at + 46 + name_len > eocd) throw bad("ZIP directory entry " + std::to_string(e) + " is corrupt");
    const std::string name = b.substr(at + 46, name_len);
    if (size == 0xffffffffu || local == 0xffffffffu) return;  // ZIP64 entry
    if (static_cast<std::uint64_t>(local) + 30 > b.size() || le(b, local, 4) != 0x04034b50u)
      throw bad("the local header of '" + name + "' is corrupt");
    const std::uint64_t data = static_cast<std::uint64_t>(local) + 30 + le(b, local + 26, 2) + le(b, local + 28, 2);
    if (data + size > b.size()) throw bad("entry '" + name + "' runs past the end of the file");
    if (method == 0 &&
        crc32(0L, reinterpret_cast<const Bytef*>(b.data() + data), static_cast<uInt>(size)) != crc)
      throw bad("entry '" + name + "' fails its CRC-32 check");
    at += 46 + name_len + extra_len + comment_len;
  }
}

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
  check_archive_integrity(path, "model file");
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
