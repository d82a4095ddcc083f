# `sceneglue report`: one self-contained HTML page per workspace (torch-free).
# The page's script and style are ours (report/assets/), embedded at build time.
sg_embed_text(report_js kReportJs ${CMAKE_CURRENT_SOURCE_DIR}/assets/report.js)
sg_embed_text(report_css kReportCss ${CMAKE_CURRENT_SOURCE_DIR}/assets/report.css)
sg_add_library(NAME sceneglue_report
  SOURCES report_page.cc match_picture.cc reconstruction_report.cc database_report.cc localization_report.cc
          ${report_js} ${report_css}
  DEPS sceneglue_eval sceneglue_localization sceneglue_colmap_bridge sceneglue_pairs sceneglue_features sceneglue_scene sceneglue_util nlohmann_json::nlohmann_json ${OpenCV_LIBS})
