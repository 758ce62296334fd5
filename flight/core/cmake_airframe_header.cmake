# Generates flight/core/airframe.hpp from the airframe parameter file
# (configs/quad/crazyflie.yaml), so that the flight core's defaults come from the one file
# the simulator reads, also in builds without yaml-cpp (SWARM_CORE_ONLY, firmware).
# Run with -DYAML=<parameter file> -DOUT=<header>. Reads the file's flat `key: value` lines;
# every key below is required and any other key is an error, so a key added to the file
# must be added here too. Numbers are copied verbatim, so the C++ compiler parses the same
# decimal text as the simulator's YAML reader.
cmake_minimum_required(VERSION 3.25)
# Errors: the reason on one line as it is (FATAL_ERROR would re-wrap it), then stop.
macro(_fail text)
  message(NOTICE "${text}")
  message(FATAL_ERROR "flight/core/airframe.hpp not generated")
endmacro()
set(_keys
  # yaml key        C++ name           kind
  mass_kg           kMass_kg           number
  inertia_kg_m2     kInertia_kg_m2     vec3
  arm_m             kArm_m             number
  kf_N_per_rpm2     kKf_N_per_rpm2     number
  km_Nm_per_rpm2    kKm_Nm_per_rpm2    number
  gravity_m_s2      kGravity_m_s2      number
  motor_tau_s       kMotorTau_s        number
  drag_N_s_per_m    kDrag_N_s_per_m    vec3
  action_scale      kActionScale       number
  max_rpm           kMaxRpm            number
  clamp_max_rpm     kClampMaxRpm       bool)

set(_num "[-+]?([0-9]+\\.?[0-9]*|\\.[0-9]+)([eE][-+]?[0-9]+)?")
if(NOT EXISTS "${YAML}")
  _fail("${YAML}: airframe parameter file not found")
endif()
file(STRINGS "${YAML}" _lines ENCODING UTF-8)
set(_seen)
foreach(_line IN LISTS _lines)
  string(REGEX REPLACE "#.*$" "" _line "${_line}")
  string(STRIP "${_line}" _line)
  if(_line STREQUAL "")
    continue()
  endif()
  if(NOT _line MATCHES "^([A-Za-z0-9_]+)[ \t]*:[ \t]*(.+)$")
    _fail("${YAML}: '${_line}': expected 'key: value'")
  endif()
  set(_key "${CMAKE_MATCH_1}")
  string(STRIP "${CMAKE_MATCH_2}" _value)
  list(FIND _keys "${_key}" _at)
  math(EXPR _mod "${_at} % 3")
  if(_at LESS 0 OR NOT _mod EQUAL 0)
    _fail("${YAML}: ${_key}: unknown key (flight/core/cmake_airframe_header.cmake)")
  endif()
  math(EXPR _name_at "${_at} + 1")
  math(EXPR _kind_at "${_at} + 2")
  list(GET _keys ${_name_at} _name)
  list(GET _keys ${_kind_at} _kind)
  if(_kind STREQUAL "number")
    if(NOT _value MATCHES "^${_num}$")
      _fail("${YAML}: ${_key}: '${_value}' is not a number")
    endif()
    set(_cpp "inline constexpr double ${_name} = ${_value};")
  elseif(_kind STREQUAL "vec3")
    if(NOT _value MATCHES "^\\[[ \t]*(${_num})[ \t]*,[ \t]*(${_num})[ \t]*,[ \t]*(${_num})[ \t]*\\]$")
      _fail("${YAML}: ${_key}: '${_value}' is not a list of 3 numbers")
    endif()
    string(REGEX REPLACE "[][ \t]" "" _list "${_value}")
    string(REPLACE "," ", " _list "${_list}")
    set(_cpp "inline constexpr double ${_name}[3] = {${_list}};")
  else()
    if(NOT _value MATCHES "^(true|false)$")
      _fail("${YAML}: ${_key}: '${_value}' is not true or false")
    endif()
    set(_cpp "inline constexpr bool ${_name} = ${_value};")
  endif()
  if("${_key}" IN_LIST _seen)
    _fail("${YAML}: ${_key}: given twice")
  endif()
  list(APPEND _seen "${_key}")
  string(APPEND _body "${_cpp}  // ${_key}\n")
endforeach()
list(LENGTH _keys _n)
math(EXPR _last "${_n} - 1")
foreach(_i RANGE 0 ${_last} 3)
  list(GET _keys ${_i} _key)
  if(NOT "${_key}" IN_LIST _seen)
    _fail("${YAML}: ${_key}: missing")
  endif()
endforeach()

file(RELATIVE_PATH _src "${CMAKE_CURRENT_LIST_DIR}/../.." "${YAML}")
set(_text "// Generated at build time from ${_src} by flight/core/cmake_airframe_header.cmake.
// Do not edit: change the parameter file (docs/design.md#airframe).
#pragma once

namespace flight {
namespace airframe {

${_body}
// Newton's iteration; std::sqrt is not constexpr in C++17. Converges to the double
// square root (a few ulp at most) for the positive values used here.
constexpr double sqrtConstexpr(double x) {
  double r = x > 1.0 ? x : 1.0;
  for (int i = 0; i < 200; ++i) r = 0.5 * (r + x / r);
  return r;
}

// Hover speed of the motor map: m g = 4 kf Omega^2 (derived, as the simulator does).
inline constexpr double kHoverRpm = sqrtConstexpr(kMass_kg * kGravity_m_s2 / (4.0 * kKf_N_per_rpm2));

}  // namespace airframe
}  // namespace flight
")
file(WRITE "${OUT}.tmp" "${_text}")
file(COPY_FILE "${OUT}.tmp" "${OUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUT}.tmp")
