#The pipeline adapter of the localization library.
cellmap_library(localization_stage SOURCES localization_stages.cpp PUBLIC_DEPS
                    cellmap::localization cellmap::pipeline cellmap::profiles)
