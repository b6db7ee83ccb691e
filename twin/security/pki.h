#pragma once
// The public-key infrastructure DDS Security's built-in plugins need (OMG DDS Security 1.1
// §9.3–9.4), on OpenSSL's libcrypto: ECDSA P-256 keys and X.509 certificates (what Fast DDS's
// PKI-DH accepts: ecdsa-with-SHA256, ECDH prime256v1), a self-signed CA, certificates it issues,
// and S/MIME signing of the governance and permissions documents (what `openssl smime -sign
// -text` writes and Fast DDS's Access-Permissions plugin verifies). Every failure throws
// std::runtime_error naming the file and OpenSSL's reason.

#include <chrono>
#include <ctime>
#include <filesystem>
#include <memory>
#include <string>

using X509 = struct x509_st;
using EVP_PKEY = struct evp_pkey_st;

namespace perch::twin::security::pki {

struct X509Deleter {
  void operator()(X509* x) const;
};
struct KeyDeleter {
  void operator()(EVP_PKEY* k) const;
};
using Certificate = std::unique_ptr<X509, X509Deleter>;
using PrivateKey = std::unique_ptr<EVP_PKEY, KeyDeleter>;

/// A certificate's validity, seconds since the epoch (UTC).
struct Validity {
  std::time_t not_before = 0;
  std::time_t not_after = 0;
};

/// A fresh ECDSA P-256 key.
[[nodiscard]] PrivateKey generate_key();

/// A self-signed CA certificate (basicConstraints CA:TRUE, keyUsage keyCertSign and cRLSign),
/// subject O=perch, CN=`common_name`.
[[nodiscard]] Certificate make_ca(const std::string& common_name, const PrivateKey& key, const Validity& validity,
                                  long serial);

/// A certificate for `subject_key`, subject O=perch, CN=`common_name`, issued and signed by the CA
/// (basicConstraints CA:FALSE, keyUsage digitalSignature and keyAgreement).
[[nodiscard]] Certificate issue(const std::string& common_name, const PrivateKey& subject_key, const Certificate& ca,
                                const PrivateKey& ca_key, const Validity& validity, long serial);

/// PEM files. Keys are written readable by their owner only (0600).
void write_certificate(const std::filesystem::path& file, const Certificate& cert);
void write_key(const std::filesystem::path& file, const PrivateKey& key);
[[nodiscard]] Certificate read_certificate(const std::filesystem::path& file);
[[nodiscard]] PrivateKey read_key(const std::filesystem::path& file);

/// The subject in RFC 2253 form, exactly as Fast DDS 2.9 prints it to match permissions grants
/// (X509_NAME_print_ex with XN_FLAG_RFC2253 & ~ASN1_STRFLGS_ESC_MSB), e.g. "CN=perch policy,O=perch".
[[nodiscard]] std::string subject_rfc2253(const Certificate& cert);
[[nodiscard]] Validity validity_of(const Certificate& cert);
/// Whether `key` is the private key of `cert`.
[[nodiscard]] bool key_matches(const Certificate& cert, const PrivateKey& key);

/// Checks that `cert` was issued by `ca` and is valid at `at`; throws naming `what` and OpenSSL's
/// reason ("certificate has expired", "certificate signature failure", ...).
void verify_certificate(const Certificate& cert, const Certificate& ca, std::time_t at, const std::string& what);

/// `text` signed by the CA as S/MIME (detached, text mode), the format of the signed governance
/// and permissions files.
[[nodiscard]] std::string smime_sign(const std::string& text, const Certificate& signer, const PrivateKey& key);
/// The content of the S/MIME file `file` if its signature verifies against `ca` (the signer's
/// certificate chains to it, the content is unaltered); throws naming the file otherwise.
[[nodiscard]] std::string smime_verify(const std::filesystem::path& file, const Certificate& ca);

/// "YYYY-MM-DDThh:mm:ss", UTC.
[[nodiscard]] std::string iso8601_utc(std::time_t t);

}  // namespace perch::twin::security::pki
