#include "checkpoint.hpp"

#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "saga/core/error.hpp"
#include "saga/core/file_io.hpp"
#include "saga/model/model_file.hpp"

namespace saga::train::detail {

void init_weights(model::PlannerNet& net, const std::string& path) {
  const model::LoadedModel from = model::load_model(path);
  model::ModelConfig theirs = from.net->config();
  theirs.seed = net->config().seed;
  if (theirs.to_yaml() != net->config().to_yaml())
    throw error("train.init_from: model file '", path, "' has another architecture:\n", from.net->config().to_yaml(),
                "\nthis run builds\n", net->config().to_yaml());
  torch::NoGradGuard no_grad;
  const auto params = from.net->named_parameters(), buffers = from.net->named_buffers();
  for (auto& p : net->named_parameters()) p.value().copy_(params[p.key()]);
  for (auto& b : net->named_buffers()) b.value().copy_(buffers[b.key()]);
}

void save_checkpoint(model::PlannerNet& net, torch::optim::AdamW& opt, const RunPosition& at,
                     const std::string& objective, const std::string& path, const std::string& log) {
  torch::serialize::OutputArchive a;
  torch::serialize::OutputArchive w, o;
  net->save(w);
  opt.save(o);
  a.write("net", w);
  a.write("optimizer", o);
  a.write("epoch", c10::IValue(static_cast<int64_t>(at.epoch)));
  a.write("step_in_epoch", c10::IValue(static_cast<int64_t>(at.step_in_epoch)));
  a.write("global_step", c10::IValue(static_cast<int64_t>(at.global_step)));
  a.write("elapsed_s", c10::IValue(at.elapsed_s));
  a.write("config", c10::IValue(net->config().to_yaml()));
  a.write("objective", c10::IValue(objective));
  if (!log.empty()) {  // deflated: a 50-epoch run's log is a megabyte of text, a tenth of that packed
    uLongf packed_size = compressBound(static_cast<uLong>(log.size()));
    std::string packed(packed_size, '\0');
    if (compress2(reinterpret_cast<Bytef*>(packed.data()), &packed_size, reinterpret_cast<const Bytef*>(log.data()),
                  static_cast<uLong>(log.size()), Z_BEST_COMPRESSION) != Z_OK)
      throw error("checkpoint '", path, "': the log could not be packed");
    packed.resize(packed_size);
    a.write("log_deflated", c10::IValue(packed));
    a.write("log_bytes", c10::IValue(static_cast<int64_t>(log.size())));
  }
  // Serialised in memory (a park file is at most kMaxParkBytes), then written by the one atomic writer.
  std::ostringstream bytes;
  a.save_to(bytes);
  write_file_atomically(path, bytes.str());
}

namespace {

RunPosition load_checkpoint_from(model::PlannerNet& net, torch::optim::AdamW& opt, const std::string& objective,
                                 const std::string& path) {
  model::check_archive_integrity(path, "checkpoint");
  torch::serialize::InputArchive a;
  try {
    a.load_from(path);
  } catch (const c10::Error& e) {
    throw error("checkpoint '", path, "' cannot be read: ", e.what_without_backtrace());
  } catch (const std::exception& e) {  // TorchScript's own parse errors are not c10::Error
    const std::string what = e.what();
    throw error("checkpoint '", path, "' cannot be read (corrupt?): ", what.substr(0, what.find('\n')));
  }
  // Each entry by name and type: a model file copied over the checkpoint, or one of another
  // build, is named as such rather than failing inside LibTorch.
  const auto value = [&](const char* key, bool (c10::IValue::*is)() const, const char* type) {
    c10::IValue v;
    if (!a.try_read(key, v) || !(v.*is)())
      throw error("checkpoint '", path, "' is not a saga training checkpoint (no ", type, " '", key,
                  "'; a model file copied over it?): use a new --out folder or remove it");
    return v;
  };
  if (value("config", &c10::IValue::isString, "text").toStringRef() != net->config().to_yaml())
    throw error("checkpoint '", path, "' was made with another model configuration; use a new --out folder");
  c10::IValue obj;
  if (a.try_read("objective", obj) && (!obj.isString() || obj.toStringRef() != objective))
    throw error("checkpoint '", path, "' was trained with other cost, augment or train settings:\n",
                obj.isString() ? obj.toStringRef() : "?", "\nthis run asks for\n", objective,
                "\npass the settings it was started with (see its manifest), or use a new --out folder");
  torch::serialize::InputArchive w, o;
  if (!a.try_read("net", w) || !a.try_read("optimizer", o))
    throw error("checkpoint '", path, "' is not a saga training checkpoint (no weights or optimiser state)");
  model::load_weights_checked(net, w, "checkpoint '" + path + "'");
  try {
    opt.load(o);
  } catch (const c10::Error& e) {
    throw error("checkpoint '", path, "': the optimiser state does not match the network: ", e.what_without_backtrace());
  }
  // The state's keys differ between LibTorch versions: each moment is checked against the
  // shapes of the parameters and for finite values, whatever its key.
  std::vector<std::vector<int64_t>> shapes;
  for (const auto& p : net->parameters()) shapes.push_back(p.sizes().vec());
  for (const auto& kv : opt.state()) {
    const auto* s = dynamic_cast<const torch::optim::AdamWParamState*>(kv.second.get());
    const auto known = [&](const torch::Tensor& t) {
      return std::find(shapes.begin(), shapes.end(), t.sizes().vec()) != shapes.end();
    };
    if (!s || !s->exp_avg().defined() || !s->exp_avg_sq().defined() || !known(s->exp_avg()) ||
        !known(s->exp_avg_sq()) || !torch::isfinite(s->exp_avg()).all().item<bool>() ||
        !torch::isfinite(s->exp_avg_sq()).all().item<bool>())
      throw error("checkpoint '", path, "': the optimiser state is corrupt (wrong shape, NaN or inf)");
  }
  const RunPosition at{static_cast<int>(value("epoch", &c10::IValue::isInt, "integer").toInt()),
                       value("step_in_epoch", &c10::IValue::isInt, "integer").toInt(),
                       value("global_step", &c10::IValue::isInt, "integer").toInt(),
                       value("elapsed_s", &c10::IValue::isDouble, "number").toDouble()};
  if (at.epoch < 0 || at.step_in_epoch < 0 || at.global_step < 0 || !std::isfinite(at.elapsed_s))
    throw error("checkpoint '", path, "' records an impossible position (epoch ", at.epoch, ", step ", at.global_step, ")");
  return at;
}

}  // namespace

RunPosition load_checkpoint(model::PlannerNet& net, torch::optim::AdamW& opt, const std::string& objective,
                            const std::string& path) {
  // Whatever LibTorch throws on a damaged checkpoint ends as a saga::Error naming the file.
  try {
    return load_checkpoint_from(net, opt, objective, path);
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    const std::string what = e.what();
    throw error("checkpoint '", path, "' is damaged: ", what.substr(0, what.find('\n')));
  }
}

std::string checkpoint_log(const std::string& path) {
  model::check_archive_integrity(path, "checkpoint");
  try {
    torch::serialize::InputArchive a;
    a.load_from(path);
    c10::IValue v, n;
    if (a.try_read("log_deflated", v) && a.try_read("log_bytes", n)) {
      if (!v.isString() || !n.isInt() || n.toInt() < 0 || n.toInt() > (int64_t{1} << 32))
        throw error("checkpoint '", path, "': its log is damaged");
      std::string log(static_cast<size_t>(n.toInt()), '\0');
      uLongf size = static_cast<uLongf>(log.size());
      const std::string& packed = v.toStringRef();
      if (uncompress(reinterpret_cast<Bytef*>(log.data()), &size, reinterpret_cast<const Bytef*>(packed.data()),
                     static_cast<uLong>(packed.size())) != Z_OK ||
          size != log.size())
        throw error("checkpoint '", path, "': its log is damaged (it does not unpack)");
      return log;
    }
    if (!a.try_read("log", v)) return "";  // the first park files kept it as text
    if (!v.isString()) throw error("checkpoint '", path, "': its log is not text");
    return v.toStringRef();
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    const std::string what = e.what();
    throw error("checkpoint '", path, "' cannot be read (corrupt?): ", what.substr(0, what.find('\n')));
  }
}

}  // namespace saga::train::detail
