# imdial_converters: dataset formats other than IM-Dial itself, and conversions between them.
# Depends on imdial_formats only.
imdial_library(converters
  src/coco.cc
  src/dataset_formats.cc
  src/yolo.cc
  src/prograsp_json.cc
  src/labelstudio_assemble.cc
  src/labelstudio_boxes.cc
  src/labelstudio_images.cc
  src/labelstudio_ingest.cc
  src/labelstudio_ingest_task.cc
  src/labelstudio_mapping.cc
  src/labelstudio_reader.cc
  src/labelstudio_stream.cc
  src/labelstudio_tasks.cc
  src/export.cc
  src/export_prompts.cc
  src/export_tsv.cc
)
target_link_libraries(imdial_converters PUBLIC imdial_formats)
