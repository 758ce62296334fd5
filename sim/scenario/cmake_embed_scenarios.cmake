# Generates builtin_scenarios.hpp from configs/scenarios/*.yaml so the built-in scenarios
# are embedded in the library but the YAML files stay the one source of truth.
# Run with -DOUT=... -DSCENARIO_DIR=... -DNAMES=a,b,c.
string(REPLACE "," ";" NAMES "${NAMES}")
set(_text "// Generated from configs/scenarios/*.yaml by sim/scenario/cmake_embed_scenarios.cmake.\n#pragma once\nnamespace sim::detail {\nstruct BuiltinScenario { const char* name; const char* yaml; };\ninline constexpr BuiltinScenario kBuiltinScenarios[] = {\n")
foreach(n IN LISTS NAMES)
  file(READ ${SCENARIO_DIR}/${n}.yaml _yaml)
  string(APPEND _text "  {\"${n}\", R\"swarm_yaml(${_yaml})swarm_yaml\"},\n")
endforeach()
string(APPEND _text "};\n}  // namespace sim::detail\n")
file(WRITE ${OUT}.tmp "${_text}")
file(COPY_FILE ${OUT}.tmp ${OUT} ONLY_IF_DIFFERENT)
