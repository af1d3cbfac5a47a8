# The pipeline adapter of the check library: plan.check_path, and the JSON of its results (which
# `cellmap check` prints too).
cellmap_library(check_stage
  SOURCES check_stages.cpp
  PUBLIC_DEPS cellmap::check cellmap::pipeline cellmap::mapping cellmap::multimap_stage)
