# DDS Security for perch's participants (issue 17, docs/security.md): roles and topic protection,
# the governance and permissions documents, the PKI on OpenSSL, and the security directory.
# No Fast DDS here: perch_dds turns a role's files into participant properties.
add_library(perch_security STATIC
  pki.cpp
  security_policy.cpp
  security_store.cpp
)
target_include_directories(perch_security PUBLIC ${PERCH_SOURCE_DIR})
target_link_libraries(perch_security PUBLIC OpenSSL::Crypto tinyxml2::tinyxml2)
