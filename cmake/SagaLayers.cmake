# The layering of the libraries, checked by the build (docs/architecture.md): every source of a
# saga_* library, and the header paired with it, includes saga headers only from the folders of
# that library and of the saga libraries it links (directly or through them). A header with no
# source is held to the rule of its folder's library.
#
# saga_write_layers(FILE) (at configure time, after every library is defined) writes the table;
# check_layers.cmake (cmake -P, at build time, target saga_layers) reads it and fails the build on
# an include a library does not link.

# The folder of a library: saga_plan_classical -> plan/classical, saga_learned -> plan/learned,
# saga_closed_loop -> train (its source sits beside the trainer's), saga_model_config -> model
# (the architecture without LibTorch).
function(saga_folder_of_target target out)
  string(REGEX REPLACE "^saga_" "" n "${target}")
  if(n STREQUAL "learned")
    set(f plan/learned)
  elseif(n STREQUAL "closed_loop")
    set(f train)
  elseif(n STREQUAL "model_config")
    set(f model)
  elseif(n MATCHES "^plan_(.+)$")
    set(f "plan/${CMAKE_MATCH_1}")
  else()
    set(f "${n}")
  endif()
  set(${out} "${f}" PARENT_SCOPE)
endfunction()

# Every saga_* library `target` links, directly or through another.
function(saga_linked_libraries target out)
  set(seen "")
  set(queue "${target}")
  while(queue)
    list(POP_FRONT queue t)
    get_target_property(libs ${t} LINK_LIBRARIES)
    if(NOT libs)
      continue()
    endif()
    foreach(l IN LISTS libs)
      string(REGEX REPLACE "^saga::" "saga_" l "${l}")
      if(l MATCHES "^saga_" AND TARGET ${l} AND NOT l IN_LIST seen)
        list(APPEND seen ${l})
        list(APPEND queue ${l})
      endif()
    endforeach()
  endwhile()
  set(${out} "${seen}" PARENT_SCOPE)
endfunction()

# One line per library: NAME|FOLDER|ALLOWED FOLDERS (,)|SOURCES (,, relative to src/).
function(saga_write_layers file)
  set(text "")
  get_property(libraries GLOBAL PROPERTY SAGA_LIBRARIES)
  foreach(t IN LISTS libraries)
    saga_folder_of_target(${t} folder)
    saga_linked_libraries(${t} linked)
    set(allowed "${folder}")
    foreach(l IN LISTS linked)
      saga_folder_of_target(${l} f)
      list(APPEND allowed "${f}")
    endforeach()
    # Folders a library includes only under a build option it is built without here (its
    # SAGA_OPTIONAL_LAYERS property, the include behind #ifdef): checked where the option is on.
    get_target_property(optional ${t} SAGA_OPTIONAL_LAYERS)
    if(optional)
      list(APPEND allowed ${optional})
    endif()
    get_target_property(sources ${t} SOURCES)
    string(REPLACE ";" "," allowed "${allowed}")
    string(REPLACE ";" "," sources "${sources}")
    string(APPEND text "${t}|${folder}|${allowed}|${sources}\n")
  endforeach()
  file(WRITE "${file}" "${text}")
endfunction()
