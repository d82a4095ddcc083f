// The option table of every pipeline step that is both a command and a
// Python function (util/option_table.h): the one place their keywords, flags,
// help, bounds and choices are declared. apps/ registers them as flags,
// python/ as keyword arguments; the defaults are the structs' own.
#pragma once

#include "pipelines/colmap_match.h"
#include "pipelines/demo.h"
#include "pipelines/extract.h"
#include "pipelines/import.h"
#include "pipelines/localize.h"
#include "pipelines/localize_inloc.h"
#include "pipelines/match.h"
#include "pipelines/merge.h"
#include "pipelines/pairs.h"
#include "pipelines/refine.h"
#include "pipelines/report.h"
#include "pipelines/sfm.h"
#include "pipelines/triangulate.h"
#include "refine/keypoint_refiner.h"
#include "util/option_table.h"

namespace sceneglue {

// Groups several tables share.
const OptionTable<KeypointRefinementOptions>& KeypointRefinementOptionTable();  // --max-shift, --patch-size, ...
const OptionTable<MatchOptions>& MatcherOptionTable();  // matcher, weights, ..., nn's distance / no_mutual / flann

// One per command (the Python function's name in brackets).
const OptionTable<ExtractOptions>& ExtractOptionTable();              // extract (extract_folder)
const OptionTable<MatchOptions>& MatchOptionTable();                  // match (match_pairs)
const OptionTable<PairsOptions>& PairsOptionTable();                  // pairs METHOD (pairs, method=)
const OptionTable<MergeOptions>& MergeOptionTable();                  // merge
const OptionTable<RefineOptions>& RefineOptionTable();                // refine
const OptionTable<ImportStepOptions>& ImportOptionTable();            // import (import_)
const OptionTable<TriangulateOptions>& TriangulateOptionTable();      // triangulate
const OptionTable<LocalizeOptions>& LocalizeOptionTable();            // localize
const OptionTable<LocalizeInlocOptions>& LocalizeInlocOptionTable();  // localize-inloc (CLI only)
const OptionTable<ColmapMatchOptions>& ColmapMatchOptionTable();      // colmap-match (colmap_match)
const OptionTable<ReportOptions>& ReportOptionTable();                // report WORKSPACE (report, workspace=)
const OptionTable<SfmOptions>& SfmOptionTable();                      // sfm (sfm); batch: all but images / out / pairs
const OptionTable<DemoOptions>& DemoOptionTable();                    // demo (CLI only)

}  // namespace sceneglue
