#include "workers/latent_map_job.hpp"

#include <algorithm>
#include <map>

#include "demea/core/error.hpp"
#include "demea/geometry/metrics.hpp"
#include "model_session.hpp"

namespace demea::studio {

namespace {

int name_index(std::map<std::string, int>& known, QStringList& names, const std::string& name) {
  const std::string key = name.empty() ? "unknown" : name;
  const auto [it, added] = known.emplace(key, static_cast<int>(names.size()));
  if (added) names << QString::fromStdString(key);
  return it->second;
}

struct Encoded {
  std::vector<Latent> latents;
  std::vector<LatentMapSample> samples;
  std::vector<SampleLabel> labels;
};

Encoded encode_dataset(const ModelSession& session, const std::string& dir, long long max_samples,
                       const Progress& progress) {
  const Dataset dataset = Dataset::open(dir, session.info().units);
  if (dataset.train().vertices() != session.meshTemplate().mesh.num_vertices())
    throw Error(dir, "the dataset's samples have " + std::to_string(dataset.train().vertices()) +
                         " vertices, the model's template " + std::to_string(session.meshTemplate().mesh.num_vertices()));
  const long long train = dataset.train().samples(), total = train + dataset.test().samples();
  if (total == 0) throw Error(dir, "the dataset has no samples to map");
  const long long count = std::min(total, std::max(1LL, max_samples));
  Encoded out;
  for (long long k = 0; k < count; ++k) {
    const long long i = k * total / count;  // evenly spread over both splits
    LatentMapSample sample;
    sample.test = i >= train;
    sample.index = sample.test ? i - train : i;
    const auto& labels = sample.test ? dataset.meta().test_labels : dataset.meta().train_labels;
    out.labels.push_back(static_cast<size_t>(sample.index) < labels.size() ? labels[static_cast<size_t>(sample.index)]
                                                                            : SampleLabel{"", "", static_cast<int>(sample.index)});
    out.samples.push_back(sample);
  }
  for (size_t start = 0; start < out.samples.size(); start += LatentMapJob::kBatch) {
    const size_t end = std::min(out.samples.size(), start + LatentMapJob::kBatch);
    std::vector<Vertices> meshes;
    for (size_t k = start; k < end; ++k) {
      const NpyArray& split = out.samples[k].test ? dataset.test() : dataset.train();
      meshes.push_back(split.sample_vertices(out.samples[k].index));
    }
    std::vector<Latent> latents = session.encodeBatch(meshes);
    const std::vector<Vertices> decoded = session.decodeBatch(latents);
    for (size_t k = start; k < end; ++k) {
      out.samples[k].error = per_vertex_error(decoded[k - start], meshes[k - start]).mean();
      out.latents.push_back(std::move(latents[k - start]));
    }
    if (!progress.update(static_cast<long long>(end), static_cast<long long>(out.samples.size()), "encoding samples"))
      throw Cancelled();
  }
  return out;
}

}  // namespace

QString LatentMapData::label(int sample) const {
  if (sample < 0 || static_cast<size_t>(sample) >= samples.size()) return {};
  const LatentMapSample& s = samples[static_cast<size_t>(sample)];
  return QObject::tr("%1 %2: %3 / %4, frame %5 (error %6 %7)")
      .arg(s.test ? QObject::tr("test") : QObject::tr("train"))
      .arg(s.index)
      .arg(identities.value(s.identity), clips.value(s.clip))
      .arg(s.frame)
      .arg(s.error, 0, 'g', 3)
      .arg(units);
}

LatentMapData make_latent_map_data(const std::vector<Latent>& latents, std::vector<LatentMapSample> samples,
                                   const std::vector<SampleLabel>& labels, const QString& units) {
  if (samples.size() != latents.size() || labels.size() != latents.size())
    throw Error("latent map: " + std::to_string(latents.size()) + " latents but " + std::to_string(samples.size()) +
                " samples and " + std::to_string(labels.size()) + " labels");
  LatentMapData data;
  data.map = std::make_shared<const LatentMap>(latents);
  data.units = units;
  std::map<std::string, int> identities, clips;
  for (size_t i = 0; i < samples.size(); ++i) {
    samples[i].identity = name_index(identities, data.identities, labels[i].identity);
    samples[i].clip = name_index(clips, data.clips, labels[i].sequence);
    samples[i].frame = labels[i].frame;
  }
  data.samples = std::move(samples);
  return data;
}

bool LatentMapJob::start(std::shared_ptr<const ModelSession> session, const QString& dataset_dir, long long max_samples) {
  if (!session) return false;
  const std::string dir = dataset_dir.toStdString();
  const QString units = QString::fromStdString(session->info().units);
  return startWork<LatentMapData>(
      [session, dir, max_samples, units](TaskProgress& progress) {
        Encoded encoded = encode_dataset(*session, dir, max_samples, progress.progressFor(0));
        return make_latent_map_data(encoded.latents, std::move(encoded.samples), encoded.labels, units);
      },
      [this](LatentMapData data) { emit finished(data); });
}

}  // namespace demea::studio
