// saga score's measure: model files over the held-out samples of a dataset or the map bank
// (saga/train/trainer.hpp's score_models and score_model).
#include <numeric>

#include "saga/core/error.hpp"
#include "saga/model/model_file.hpp"
#include "saga/train/trainer.hpp"
#include "batch.hpp"
#include "evaluation.hpp"
#include "training_data.hpp"

namespace saga::train {

void score_models(const std::vector<std::string>& model_paths, const ScoreJob& job,
                  const std::function<void(const std::string& path, const ScoreReport&)>& each) {
  std::unique_ptr<detail::TrainingData> data;
  std::unique_ptr<Dataset> ds;  // for --all
  std::shared_ptr<const EsdfBank> esdf;
  if (job.data_dir.empty()) {
    data = detail::open_bank_data(job.bank, job.bank_geometry, job.camera, job.train, /*training=*/false);
  } else if (job.all_samples) {
    ds = std::make_unique<Dataset>(Dataset::open(job.data_dir));
    esdf = std::make_shared<const EsdfBank>(ds->esdfs(), job.train.fused);
  } else {
    data = detail::open_dataset_data(job.data_dir, job.train);
  }
  detail::use_threads(job.train);
  for (const std::string& path : model_paths) {
    model::LoadedModel loaded = model::load_model(path);
    model::PlannerNet& net = loaded.net;
    const model::ModelConfig& mc = net->config();
    const int width = data ? data->width() : ds->width(), height = data ? data->height() : ds->height();
    if (width != mc.input_width || height != mc.input_height)
      throw error(job.data_dir.empty() ? std::string("the map bank's camera") : "dataset '" + job.data_dir + "'",
                  " gives ", width, "x", height, " depth images, model '", path, "' expects ", mc.input_width, "x",
                  mc.input_height);
    detail::Averages a;
    if (data) {
      a = data->validate(net, mc, job.train, job.weights, job.augment);
    } else {
      std::vector<std::int64_t> samples(static_cast<size_t>(detail::usable_samples(*ds, job.train)));
      std::iota(samples.begin(), samples.end(), 0);
      a = detail::evaluate_on(net, *ds, samples, esdf, mc, job.train, job.weights, job.augment);
    }
    ScoreReport r;
    const double k = 1.0 / std::max<std::int64_t>(1, a.n);
    r.samples = a.n;
    r.loss = a.loss * k;
    r.score_loss = a.score * k;
    r.mean_cost = a.traj * k;
    r.ranking = a.ranking;
    each(path, r);
  }
}

ScoreReport score_model(const std::string& model_path, const std::string& data_dir, const TrainConfig& tc,
                        const CostWeights& weights, const AugmentConfig& aug, bool all_samples) {
  if (data_dir.empty()) throw error("score_model needs a dataset folder (score_models measures on the map bank)");
  ScoreJob job;
  job.data_dir = data_dir;
  job.all_samples = all_samples;
  job.train = tc;
  job.weights = weights;
  job.augment = aug;
  ScoreReport out;
  score_models({model_path}, job, [&](const std::string&, const ScoreReport& r) { out = r; });
  return out;
}

}  // namespace saga::train
