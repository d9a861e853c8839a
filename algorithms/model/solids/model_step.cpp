// The STEP side of model_export.hpp: an XCAF assembly written by STEPCAFControl_Writer (AP214,
// metres) with the products renamed and given user defined attributes after the transfer, and
// the read-back through STEPCAFControl_Reader.
//
// OCCT 7.6 writes a label's TDataStd_Name as the PRODUCT's id and name (prototype labels) and as
// the NEXT_ASSEMBLY_USAGE_OCCURRENCE's name (component labels); it has no writer for attributes
// (metadata came in 7.8), so they are added to the transferred StepData model: per component a
// PROPERTY_DEFINITION('user defined attributes', ..., its PRODUCT_DEFINITION), a
// PROPERTY_DEFINITION_REPRESENTATION and a REPRESENTATION of DESCRIPTIVE_REPRESENTATION_ITEMs
// (name = attribute, description = value), the pattern of the CAx-IF recommended practice for user
// defined attributes and the PDM usage guide's additional part properties. A product is found in
// the transferred model by a unique placeholder name given to its prototype label.
#include "algorithms/model/solids/model_step.hpp"

#include <IFSelect_ReturnStatus.hxx>
#include <Interface_EntityIterator.hxx>
#include <Interface_Static.hxx>
#include <Message.hxx>
#include <Message_Messenger.hxx>
#include <Message_PrinterOStream.hxx>
#include <STEPCAFControl_Reader.hxx>
#include <STEPCAFControl_Writer.hxx>
#include <STEPControl_Controller.hxx>
#include <STEPControl_Reader.hxx>
#include <STEPControl_Writer.hxx>
#include <StepBasic_Product.hxx>
#include <StepBasic_ProductDefinition.hxx>
#include <StepBasic_ProductDefinitionFormation.hxx>
#include <StepData_StepModel.hxx>
#include <StepRepr_CharacterizedDefinition.hxx>
#include <StepRepr_DescriptiveRepresentationItem.hxx>
#include <StepRepr_HArray1OfRepresentationItem.hxx>
#include <StepRepr_PropertyDefinition.hxx>
#include <StepRepr_PropertyDefinitionRepresentation.hxx>
#include <StepRepr_RepresentationContext.hxx>
#include <StepRepr_RepresentedDefinition.hxx>
#include <TCollection_AsciiString.hxx>
#include <TCollection_HAsciiString.hxx>
#include <TDF_LabelSequence.hxx>
#include <TDF_Tool.hxx>
#include <TDataStd_Name.hxx>
#include <TDocStd_Document.hxx>
#include <TopLoc_Location.hxx>
#include <TransferBRep.hxx>
#include <Transfer_TransientProcess.hxx>
#include <XCAFApp_Application.hxx>
#include <XCAFDoc_DocumentTool.hxx>
#include <XCAFDoc_ShapeTool.hxx>
#include <XSControl_TransferReader.hxx>
#include <XSControl_WorkSession.hxx>
#include <filesystem>
#include <map>
#include <mutex>
#include <system_error>

#include "algorithms/model/solids/model_export.hpp"
#include "algorithms/model/solids/solid_shape.hpp"

namespace asbuilt {

namespace {

constexpr const char* kAttributesName = "user defined attributes";

// OCCT's translation parameters (Interface_Static) and its default messenger are process-wide.
std::mutex& StepMutex() {
  static std::mutex mutex;
  return mutex;
}

// OCCT prints transfer statistics to standard output, where the CLI writes its JSON: its console
// printers go (messages still reach printers a caller adds).
void QuietOcct() {
  static std::once_flag once;
  std::call_once(once, [] {
    Message::DefaultMessenger()->RemovePrinters(STANDARD_TYPE(Message_PrinterOStream));
  });
}

// Closes an XCAF document when the scope ends.
class Document {
 public:
  Document() {
    XCAFApp_Application::GetApplication()->NewDocument("MDTV-XCAF", doc_);
    XCAFDoc_DocumentTool::SetLengthUnit(doc_, 1.0);  // metres
  }
  ~Document() { XCAFApp_Application::GetApplication()->Close(doc_); }
  Document(const Document&) = delete;
  Document& operator=(const Document&) = delete;
  Handle(TDocStd_Document) & get() { return doc_; }
  Handle(XCAFDoc_ShapeTool) shapes() { return XCAFDoc_DocumentTool::ShapeTool(doc_->Main()); }

 private:
  Handle(TDocStd_Document) doc_;
};

Handle(TCollection_HAsciiString) Ascii(const std::string& text) {
  return new TCollection_HAsciiString(text.c_str());
}

std::string Text(const Handle(TCollection_HAsciiString) & text) {
  return text.IsNull() ? std::string() : std::string(text->ToCString());
}

std::string LabelName(const TDF_Label& label) {
  Handle(TDataStd_Name) name;
  if (!label.FindAttribute(TDataStd_Name::GetID(), name)) return {};
  return TCollection_AsciiString(name->Get()).ToCString();  // UTF-8
}

std::string Placeholder(std::size_t index) {
  return "asbuilt-export-component-" + std::to_string(index);
}

// The product's description: "pipe; ASME B36.10M; NPS 8; STD" (empty fields left out).
std::string Description(const Feature& feature) {
  std::string text(FeatureTypeName(feature.geometry));
  for (const std::string* field :
       {&feature.standard.standard, &feature.standard.size, &feature.standard.schedule})
    if (!field->empty()) text += "; " + *field;
  return text;
}

std::vector<std::pair<std::string, std::string>> Attributes(const Feature& feature) {
  std::vector<std::pair<std::string, std::string>> attributes = {
      {"id", std::to_string(feature.id)}, {"type", std::string(FeatureTypeName(feature.geometry))}};
  if (!feature.standard.standard.empty())
    attributes.emplace_back("standard", feature.standard.standard);
  if (!feature.standard.size.empty()) attributes.emplace_back("size", feature.standard.size);
  if (!feature.standard.schedule.empty())
    attributes.emplace_back("schedule", feature.standard.schedule);
  // A steel member's section kind: a round bar and a square bar of one size differ only here.
  if (const auto* steel = std::get_if<SteelFeature>(&feature.geometry))
    attributes.emplace_back("section", std::string(SectionKindName(steel->kind)));
  return attributes;
}

// The property_definition → representation tree of `feature`'s attributes on `definition`.
Handle(StepRepr_PropertyDefinitionRepresentation)
    AttributeTree(const Feature& feature, const Handle(StepBasic_ProductDefinition) & definition,
                  const Handle(StepRepr_RepresentationContext) & context) {
  const auto attributes = Attributes(feature);
  Handle(StepRepr_HArray1OfRepresentationItem) items =
      new StepRepr_HArray1OfRepresentationItem(1, static_cast<int>(attributes.size()));
  for (std::size_t i = 0; i < attributes.size(); ++i) {
    Handle(StepRepr_DescriptiveRepresentationItem) item =
        new StepRepr_DescriptiveRepresentationItem;
    item->Init(Ascii(attributes[i].first), Ascii(attributes[i].second));
    items->SetValue(static_cast<int>(i) + 1, item);
  }
  Handle(StepRepr_Representation) representation = new StepRepr_Representation;
  representation->Init(Ascii(kAttributesName), items, context);
  StepRepr_CharacterizedDefinition characterized;
  characterized.SetValue(definition);
  Handle(StepRepr_PropertyDefinition) property = new StepRepr_PropertyDefinition;
  property->Init(Ascii(kAttributesName), true, Ascii("asbuilt feature"), characterized);
  StepRepr_RepresentedDefinition represented;
  represented.SetValue(property);
  Handle(StepRepr_PropertyDefinitionRepresentation) tree =
      new StepRepr_PropertyDefinitionRepresentation;
  tree->Init(represented, representation);
  return tree;
}

// Renames the products from their placeholders and attaches the attributes; kInternal when a
// component's product is not in the transferred model.
Status DecorateProducts(const Handle(Interface_InterfaceModel) & model,
                        const std::vector<const Feature*>& features,
                        const std::vector<std::string>& names) {
  std::map<std::string, std::size_t> index;
  for (std::size_t i = 0; i < features.size(); ++i)
    index.emplace(Placeholder(i), i);
  std::vector<Handle(StepBasic_ProductDefinition)> definitions(features.size());
  for (int e = 1; e <= model->NbEntities(); ++e) {
    const auto definition = Handle(StepBasic_ProductDefinition)::DownCast(model->Value(e));
    if (definition.IsNull() || definition->Formation().IsNull()) continue;
    const Handle(StepBasic_Product) product = definition->Formation()->OfProduct();
    if (product.IsNull()) continue;
    const auto found = index.find(Text(product->Name()));
    if (found == index.end()) continue;
    const std::size_t i = found->second;
    product->SetId(Ascii(names[i]));
    product->SetName(Ascii(names[i]));
    product->SetDescription(Ascii(Description(*features[i])));
    definitions[i] = definition;
  }
  Handle(StepRepr_RepresentationContext) context = new StepRepr_RepresentationContext;
  context->Init(Ascii(kAttributesName), Ascii("asbuilt feature attributes"));
  for (std::size_t i = 0; i < features.size(); ++i) {
    if (definitions[i].IsNull())
      return Status::Internal("the STEP transfer has no product for " +
                              DescribeFeature(*features[i]));
    model->AddWithRefs(AttributeTree(*features[i], definitions[i], context));
  }
  return Status::Ok();
}

// The writer's statics in metres. They exist only once STEP's controller has been initialised:
// set before that (the first STEP write of a process) they were silently ignored, and the file
// came out in millimetres — in metres from the second write on, so a long-running server wrote
// other bytes than the CLI.
void SetStepStatics() {
  STEPControl_Controller::Init();
  Interface_Static::SetCVal("write.step.schema", "AP214IS");
  Interface_Static::SetCVal("write.step.unit", "M");
  Interface_Static::SetCVal("xstep.cascade.unit", "M");
}

// Writes the transferred document beside `path` and renames it there: an interrupted export
// never looks finished.
Status WriteWhole(STEPCAFControl_Writer& writer, const std::string& path) {
  const std::string partial = path + ".partial";
  if (writer.Write(partial.c_str()) != IFSelect_RetDone) {
    std::error_code ignored;
    std::filesystem::remove(partial, ignored);
    return Status::IoError(path + ": OCCT could not write the STEP file");
  }
  std::error_code error;
  std::filesystem::rename(partial, path, error);
  if (error) return Status::IoError(path + ": " + error.message());
  return Status::Ok();
}

}  // namespace

std::string ComponentName(const Feature& feature) {
  if (!feature.name.empty()) return feature.name;
  return std::string(FeatureTypeName(feature.geometry)) + " " + std::to_string(feature.id);
}

Status WriteStepAssembly(const std::vector<const Feature*>& features,
                         const std::vector<Solid>& solids, const std::string& model_name,
                         const std::string& path) {
  std::lock_guard lock(StepMutex());
  QuietOcct();
  try {
    SetStepStatics();
    Document doc;
    const Handle(XCAFDoc_ShapeTool) shapes = doc.shapes();
    shapes->SetAutoNaming(false);
    const TDF_Label root = shapes->NewShape();
    TDataStd_Name::Set(root, TCollection_ExtendedString(model_name.c_str(), /*isMultiByte=*/true));
    std::vector<std::string> names;
    for (std::size_t i = 0; i < features.size(); ++i) {
      names.push_back(ComponentName(*features[i]));
      const TDF_Label prototype = shapes->AddShape(solids[i].shape().shape, /*makeAssembly=*/false);
      TDataStd_Name::Set(prototype, TCollection_ExtendedString(Placeholder(i).c_str()));
      const TDF_Label component = shapes->AddComponent(root, prototype, TopLoc_Location());
      TDataStd_Name::Set(component, TCollection_ExtendedString(names[i].c_str(), true));
    }
    shapes->UpdateAssemblies();
    STEPCAFControl_Writer writer;
    // Pcurves written (the default; WriteStepSolids turns them off for its planar solids, and
    // the setting is the process's): features have curved faces.
    Interface_Static::SetIVal("write.surfacecurve.mode", 1);
    writer.SetNameMode(true);
    writer.SetColorMode(false);
    writer.SetLayerMode(false);
    if (!writer.Transfer(doc.get(), STEPControl_AsIs))
      return Status::Unsupported(path + ": OCCT could not transfer the model to STEP");
    ASBUILT_RETURN_IF_ERROR(DecorateProducts(writer.ChangeWriter().WS()->Model(), features, names));
    return WriteWhole(writer, path);
  } catch (const Standard_Failure& failure) {
    return Status::Unsupported(path + ": STEP export failed: " + OcctMessage(failure));
  }
}

Status WriteStepSolid(const Solid& solid, const std::string& name, const std::string& path) {
  const std::vector<std::pair<std::string, Solid>> one = {{name, solid}};
  return WriteStepSolids(one, path);
}

Status WriteStepSolids(std::span<const std::pair<std::string, Solid>> solids,
                       const std::string& path) {
  std::lock_guard lock(StepMutex());
  QuietOcct();
  try {
    SetStepStatics();
    Document doc;
    const Handle(XCAFDoc_ShapeTool) shapes = doc.shapes();
    shapes->SetAutoNaming(false);
    for (const auto& [name, solid] : solids) {
      const TDF_Label label = shapes->AddShape(solid.shape().shape, /*makeAssembly=*/false);
      TDataStd_Name::Set(label, TCollection_ExtendedString(name.c_str(), /*isMultiByte=*/true));
    }
    STEPCAFControl_Writer writer;
    // No pcurves: these solids are the update's mesh solids (§4.7), all planar faces bounded by
    // lines, whose 2D curves any reader recomputes exactly; they were half the file's entities,
    // and of its writing time and memory. Set once the writer
    // exists: its statics are created with their defaults on the first STEP use of a process.
    Interface_Static::SetIVal("write.surfacecurve.mode", 0);
    writer.SetNameMode(true);
    writer.SetColorMode(false);
    writer.SetLayerMode(false);
    if (!writer.Transfer(doc.get(), STEPControl_AsIs))
      return Status::Unsupported(path + ": OCCT could not transfer the solid to STEP");
    return WriteWhole(writer, path);
  } catch (const Standard_Failure& failure) {
    return Status::Unsupported(path + ": STEP export failed: " + OcctMessage(failure));
  }
}

namespace {

struct ProductInfo {
  std::string description;
  std::vector<std::pair<std::string, std::string>> attributes;
};

// The label's entry ("0:1:1:3"): its key in maps.
std::string Entry(const TDF_Label& label) {
  TCollection_AsciiString entry;
  TDF_Tool::Entry(label, entry);
  return entry.ToCString();
}

// The attributes and descriptions of products, by the entry of the XCAF label their shapes went to.
std::map<std::string, ProductInfo> ReadProductInfo(const STEPCAFControl_Reader& reader,
                                                   const Handle(XCAFDoc_ShapeTool) & shapes) {
  std::map<std::string, ProductInfo> info;
  const Handle(XSControl_WorkSession)& session = reader.Reader().WS();
  const Handle(Interface_InterfaceModel) model = session->Model();
  const Handle(Transfer_TransientProcess) process = session->TransferReader()->TransientProcess();
  auto label_of = [&](const Handle(StepBasic_ProductDefinition) & definition) -> TDF_Label {
    TDF_Label label;
    const TopoDS_Shape shape = TransferBRep::ShapeResult(process, definition);
    if (!shape.IsNull()) shapes->Search(shape, label, false, false, false);
    return label;
  };
  for (int e = 1; e <= model->NbEntities(); ++e) {
    if (const auto definition = Handle(StepBasic_ProductDefinition)::DownCast(model->Value(e));
        !definition.IsNull() && !definition->Formation().IsNull() &&
        !definition->Formation()->OfProduct().IsNull()) {
      const TDF_Label label = label_of(definition);
      if (!label.IsNull())
        info[Entry(label)].description = Text(definition->Formation()->OfProduct()->Description());
      continue;
    }
    const auto tree = Handle(StepRepr_PropertyDefinitionRepresentation)::DownCast(model->Value(e));
    if (tree.IsNull()) continue;
    const Handle(StepRepr_PropertyDefinition) property = tree->Definition().PropertyDefinition();
    if (property.IsNull() || Text(property->Name()) != kAttributesName) continue;
    const Handle(StepBasic_ProductDefinition) definition =
        property->Definition().ProductDefinition();
    const Handle(StepRepr_Representation) representation = tree->UsedRepresentation();
    if (definition.IsNull() || representation.IsNull() || representation->Items().IsNull())
      continue;
    const TDF_Label label = label_of(definition);
    if (label.IsNull()) continue;
    for (int i = 1; i <= representation->NbItems(); ++i) {
      const auto item =
          Handle(StepRepr_DescriptiveRepresentationItem)::DownCast(representation->ItemsValue(i));
      if (!item.IsNull())
        info[Entry(label)].attributes.emplace_back(Text(item->Name()), Text(item->Description()));
    }
  }
  return info;
}

void CollectLeaves(const Handle(XCAFDoc_ShapeTool) & shapes, const TDF_Label& label,
                   const std::string& instance_name, const TopoDS_Shape& placed,
                   const std::map<std::string, ProductInfo>& info, std::vector<StepSolid>& out) {
  if (XCAFDoc_ShapeTool::IsAssembly(label)) {
    TDF_LabelSequence components;
    XCAFDoc_ShapeTool::GetComponents(label, components);
    for (int i = 1; i <= components.Length(); ++i) {
      TDF_Label referred;
      if (!XCAFDoc_ShapeTool::GetReferredShape(components(i), referred)) continue;
      CollectLeaves(shapes, referred, LabelName(components(i)),
                    XCAFDoc_ShapeTool::GetShape(components(i)), info, out);
    }
    return;
  }
  StepSolid leaf{instance_name.empty() ? LabelName(label) : instance_name,
                 {},
                 {},
                 SolidOf(placed.IsNull() ? XCAFDoc_ShapeTool::GetShape(label) : placed)};
  if (const auto found = info.find(Entry(label)); found != info.end()) {
    leaf.description = found->second.description;
    leaf.attributes = found->second.attributes;
  }
  out.push_back(std::move(leaf));
}

}  // namespace

Result<std::vector<StepSolid>> ReadStepSolids(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error))
    return Status::NotFound(path + ": no such STEP file");
  std::lock_guard lock(StepMutex());
  QuietOcct();
  try {
    Interface_Static::SetCVal("xstep.cascade.unit", "M");
    STEPCAFControl_Reader reader;
    reader.SetNameMode(true);
    reader.SetColorMode(false);
    reader.SetLayerMode(false);
    if (reader.ReadFile(path.c_str()) != IFSelect_RetDone)
      return Status::BadInput(path + ": not a STEP file OCCT can read");
    Document doc;
    if (!reader.Transfer(doc.get()))
      return Status::Unsupported(path + ": OCCT could not transfer the STEP file's shapes");
    const Handle(XCAFDoc_ShapeTool) shapes = doc.shapes();
    const auto info = ReadProductInfo(reader, shapes);
    TDF_LabelSequence roots;
    shapes->GetFreeShapes(roots);
    std::vector<StepSolid> solids;
    for (int i = 1; i <= roots.Length(); ++i)
      CollectLeaves(shapes, roots(i), "", TopoDS_Shape(), info, solids);
    return solids;
  } catch (const Standard_Failure& failure) {
    return Status::Unsupported(path + ": STEP read failed: " + OcctMessage(failure));
  }
}

}  // namespace asbuilt
