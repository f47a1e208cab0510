# nodes/check_layering.cmake on generated files (cmake -P, -DCHECK=<the script> -DWORK=<scratch folder>):
# a header of an undeclared domain, the umbrella header and a ".." path are refused word for word, and a
# domain's own, declared and framework headers pass.
file(REMOVE_RECURSE "${WORK}")
file(WRITE "${WORK}/nodes/eval/wrong.cpp"
     "#include \"nodes/eval/wrong.h\"\n\n#include <vector>\n\n#include \"framework/error.h\"\n"
     "#include \"nodes/denoise/local_stats.h\"\n  #  include \"nodes/register_all.h\"\n#include \"../denoise/x.h\"\n"
     "#include <nodes/io/nifti.h>\n")
file(WRITE "${WORK}/nodes/eval/fine.cpp"
     "#include \"nodes/eval/fine.h\"\n#include \"framework/context.h\"\n#include \"nodes/image/local_stats.h\"\n"
     "#include \"nodes/types/image.h\"\n#include <vector>\n#include <nodes/image/gaussian.h>\n")

function(check files expect_failure expected)
  execute_process(COMMAND ${CMAKE_COMMAND} -DDOMAIN=eval -DALLOWED=types,image "-DFILES=${files}" -DROOT=${WORK}
                          -DSTAMP=${WORK}/eval.ok -P ${CHECK}
                  RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_VARIABLE out)
  if(expect_failure AND rc EQUAL 0)
    message(FATAL_ERROR "the check passed ${files}")
  elseif(NOT expect_failure AND NOT rc EQUAL 0)
    message(FATAL_ERROR "the check refused ${files}:\n${err}")
  endif()
  string(FIND "${err}" "${expected}" at)
  if(at LESS 0)
    message(FATAL_ERROR "expected\n${expected}\nin\n${err}")
  endif()
endfunction()

check("${WORK}/nodes/eval/wrong.cpp" TRUE
      "error: nodes/eval/wrong.cpp:6: includes \"nodes/denoise/local_stats.h\", but eval does not depend on denoise\n\
help: move the shared code into a domain both may include (e.g. nodes/image), or declare the dependency: \
mf_domain(eval DEPS ... denoise) in nodes/CMakeLists.txt\n\
error: nodes/eval/wrong.cpp:7: includes \"nodes/register_all.h\", but a node domain may include only framework/ \
and the nodes/ domains it declares\n\
help: declare what eval needs in nodes/CMakeLists.txt (mf_domain(eval DEPS ...))\n\
error: nodes/eval/wrong.cpp:8: includes \"../denoise/x.h\", climbs out of its folder with '..'\n\
help: include it from the project root, e.g. \"nodes/eval/x.h\"\n\
error: nodes/eval/wrong.cpp:9: includes \"nodes/io/nifti.h\", but eval does not depend on io\n")
check("${WORK}/nodes/eval/wrong.cpp" TRUE "nodes/eval: 4 include(s) break the layering")
if(EXISTS "${WORK}/eval.ok")
  message(FATAL_ERROR "a refused domain got its stamp")
endif()
check("${WORK}/nodes/eval/fine.cpp" FALSE "")
if(NOT EXISTS "${WORK}/eval.ok")
  message(FATAL_ERROR "a passing domain got no stamp")
endif()
