// The feature model's calls of client::Client (client.hpp): Archive.model, modelHistory,
// modelMesh and Writer.editModel, undoModel, redoModel.
#include <kj/debug.h>

#include "engine/api/client.hpp"
#include "engine/api/client_impl.hpp"

namespace asbuilt::client {
namespace {

void SetModelRequest(std::optional<std::uint64_t> version, wire::ModelRequest::Builder out) {
  out.setAtHead(!version.has_value());
  out.setVersion(version.value_or(0));
}

}  // namespace

std::string Client::Model(std::optional<std::uint64_t> version) {
  return impl_->Call([&] {
    auto request = impl_->archive.modelRequest();
    SetModelRequest(version, request.initRequest());
    return ToString(request.send().wait(impl_->rpc.getWaitScope()).getJson());
  });
}

std::string Client::ModelHistory() {
  return impl_->Call([&] {
    return ToString(
        impl_->archive.modelHistoryRequest().send().wait(impl_->rpc.getWaitScope()).getJson());
  });
}

std::string Client::PoseHistory(std::optional<std::uint32_t> scan) {
  return impl_->Call([&] {
    auto request = impl_->archive.poseHistoryRequest();
    request.setScan(scan.value_or(0));
    request.setOneScan(scan.has_value());
    return ToString(request.send().wait(impl_->rpc.getWaitScope()).getJson());
  });
}

std::string Client::EditModel(const std::string& json, const std::string& token) {
  return impl_->Call([&] {
    auto open = impl_->archive.openWriterRequest();
    open.setToken(token);
    auto request = open.send().getWriter().editModelRequest();
    request.setJson(json);
    return ToString(request.send().wait(impl_->rpc.getWaitScope()).getJson());
  });
}

std::string Client::UndoModel(const std::string& token) {
  return impl_->Call([&] {
    auto open = impl_->archive.openWriterRequest();
    open.setToken(token);
    auto request = open.send().getWriter().undoModelRequest();
    return ToString(request.send().wait(impl_->rpc.getWaitScope()).getJson());
  });
}

std::string Client::RedoModel(const std::string& token) {
  return impl_->Call([&] {
    auto open = impl_->archive.openWriterRequest();
    open.setToken(token);
    auto request = open.send().getWriter().redoModelRequest();
    return ToString(request.send().wait(impl_->rpc.getWaitScope()).getJson());
  });
}

ModelMeshes Client::ModelMesh(const ModelMeshQuery& query) {
  return impl_->Call([&] {
    auto request = impl_->archive.modelMeshRequest();
    auto r = request.initRequest();
    SetModelRequest(query.version, r.initModel());
    auto ids = r.initFeatures(static_cast<unsigned>(query.features.size()));
    for (unsigned i = 0; i < query.features.size(); ++i)
      ids.set(i, query.features[i]);
    r.setChordalTolerance(query.chordal_tolerance);
    auto response = request.send().wait(impl_->rpc.getWaitScope());
    ModelMeshes out;
    out.version = response.getVersion();
    for (const auto m : response.getMeshes())
      out.meshes.push_back({m.getId(), ToVector<float>(m.getVertices()),
                            ToVector<std::uint32_t>(m.getTriangles()), m.getSolidVolume()});
    return out;
  });
}

}  // namespace asbuilt::client
