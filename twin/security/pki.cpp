#include "twin/security/pki.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>

namespace perch::twin::security::pki {

void X509Deleter::operator()(X509* x) const { X509_free(x); }
void KeyDeleter::operator()(EVP_PKEY* k) const { EVP_PKEY_free(k); }

namespace {

struct BioDeleter {
  void operator()(BIO* b) const { BIO_free_all(b); }
};
using Bio = std::unique_ptr<BIO, BioDeleter>;

// OpenSSL's queued reasons, oldest first, emptied. (Each public function starts with an empty
// queue, so nothing left by another caller, e.g. Fast DDS, is reported as perch's reason.)
std::string openssl_reason() {
  std::string out;
  for (unsigned long e = ERR_get_error(); e != 0; e = ERR_get_error()) {
    char buf[256];
    ERR_error_string_n(e, buf, sizeof buf);
    out += (out.empty() ? "" : "; ") + std::string(buf);
  }
  return out.empty() ? "no reason given by OpenSSL" : out;
}

[[noreturn]] void fail(const std::string& what) { throw std::runtime_error(what + ": " + openssl_reason()); }

void check(int ok, const char* what) {
  if (ok != 1) fail(what);
}

std::string bio_text(BIO* b) {
  char* data = nullptr;
  const long n = BIO_get_mem_data(b, &data);
  return n > 0 ? std::string(data, static_cast<std::size_t>(n)) : std::string();
}

Bio memory_bio() {
  Bio b(BIO_new(BIO_s_mem()));
  if (!b) fail("BIO_new");
  return b;
}

Bio read_file_bio(const std::filesystem::path& file, const char* what) {
  if (!std::filesystem::exists(file)) {
    throw std::runtime_error(std::string(what) + " file '" + file.string() + "' does not exist");
  }
  Bio b(BIO_new_file(file.c_str(), "r"));
  if (!b) fail(std::string("cannot open ") + what + " file '" + file.string() + "'");
  return b;
}

void set_name(X509_NAME* name, const std::string& common_name) {
  check(
      X509_NAME_add_entry_by_txt(name, "O", MBSTRING_UTF8, reinterpret_cast<const unsigned char*>("perch"), -1, -1, 0),
      "X509_NAME O");
  check(X509_NAME_add_entry_by_txt(name, "CN", MBSTRING_UTF8,
                                   reinterpret_cast<const unsigned char*>(common_name.c_str()), -1, -1, 0),
        "X509_NAME CN");
}

void add_extension(X509* cert, X509* issuer, int nid, const char* value) {
  X509V3_CTX ctx;
  X509V3_set_ctx_nodb(&ctx);
  X509V3_set_ctx(&ctx, issuer, cert, nullptr, nullptr, 0);
  X509_EXTENSION* ext = X509V3_EXT_conf_nid(nullptr, &ctx, nid, value);
  if (ext == nullptr) fail(std::string("X509 extension ") + value);
  const int ok = X509_add_ext(cert, ext, -1);
  X509_EXTENSION_free(ext);
  check(ok, "X509_add_ext");
}

// A certificate for `key` with `common_name`, validity and serial; issuer and signature after.
Certificate new_certificate(const std::string& common_name, const PrivateKey& key, const Validity& v, long serial) {
  Certificate cert(X509_new());
  if (!cert) fail("X509_new");
  check(X509_set_version(cert.get(), 2), "X509_set_version");  // v3
  check(ASN1_INTEGER_set(X509_get_serialNumber(cert.get()), serial), "serial");
  if (ASN1_TIME_set(X509_getm_notBefore(cert.get()), v.not_before) == nullptr) fail("notBefore");
  if (ASN1_TIME_set(X509_getm_notAfter(cert.get()), v.not_after) == nullptr) fail("notAfter");
  check(X509_set_pubkey(cert.get(), key.get()), "X509_set_pubkey");
  set_name(X509_get_subject_name(cert.get()), common_name);
  return cert;
}

}  // namespace

PrivateKey generate_key() {
  ERR_clear_error();
  PrivateKey key(EVP_EC_gen("P-256"));
  if (!key) fail("generating an EC P-256 key");
  return key;
}

Certificate make_ca(const std::string& common_name, const PrivateKey& key, const Validity& validity, long serial) {
  Certificate cert = new_certificate(common_name, key, validity, serial);
  check(X509_set_issuer_name(cert.get(), X509_get_subject_name(cert.get())), "X509_set_issuer_name");
  add_extension(cert.get(), cert.get(), NID_basic_constraints, "critical,CA:TRUE");
  add_extension(cert.get(), cert.get(), NID_key_usage, "critical,keyCertSign,cRLSign,digitalSignature");
  add_extension(cert.get(), cert.get(), NID_subject_key_identifier, "hash");
  if (X509_sign(cert.get(), key.get(), EVP_sha256()) <= 0) fail("signing the CA certificate");
  return cert;
}

Certificate issue(const std::string& common_name, const PrivateKey& subject_key, const Certificate& ca,
                  const PrivateKey& ca_key, const Validity& validity, long serial) {
  Certificate cert = new_certificate(common_name, subject_key, validity, serial);
  check(X509_set_issuer_name(cert.get(), X509_get_subject_name(ca.get())), "X509_set_issuer_name");
  add_extension(cert.get(), ca.get(), NID_basic_constraints, "critical,CA:FALSE");
  add_extension(cert.get(), ca.get(), NID_key_usage, "critical,digitalSignature,keyAgreement");
  // TLS-client use only: without an extended key usage OpenSSL would accept this certificate as an
  // S/MIME signer, so any role's key could sign permissions granting itself anything (the CA is
  // both identity and permissions CA). With it, PKCS7_verify's S/MIME purpose refuses it, in
  // perch's checks and in Fast DDS's own (PKI-DH's chain check sets no purpose: it still
  // authenticates).
  add_extension(cert.get(), ca.get(), NID_ext_key_usage, "clientAuth");
  add_extension(cert.get(), ca.get(), NID_authority_key_identifier, "keyid:always");
  if (X509_sign(cert.get(), ca_key.get(), EVP_sha256()) <= 0) fail("signing the certificate of " + common_name);
  return cert;
}

void write_certificate(const std::filesystem::path& file, const Certificate& cert) {
  Bio out(BIO_new_file(file.c_str(), "w"));
  if (!out) fail("cannot write certificate file '" + file.string() + "'");
  check(PEM_write_bio_X509(out.get(), cert.get()), ("writing '" + file.string() + "'").c_str());
}

void write_key(const std::filesystem::path& file, const PrivateKey& key) {
  ERR_clear_error();
  // Created 0600 (never readable by others, not even for a moment), not through a planted
  // symlink; a key already there (renew) is removed first.
  std::filesystem::remove(file);
  const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, S_IRUSR | S_IWUSR);
  if (fd < 0) throw std::runtime_error("cannot create key file '" + file.string() + "': " + std::strerror(errno));
  std::FILE* f = ::fdopen(fd, "w");
  if (f == nullptr) {
    ::close(fd);
    throw std::runtime_error("cannot write key file '" + file.string() + "'");
  }
  const int ok = PEM_write_PrivateKey(f, key.get(), nullptr, nullptr, 0, nullptr, nullptr);
  if (std::fclose(f) != 0 || ok != 1) fail("writing '" + file.string() + "'");
}

Certificate read_certificate(const std::filesystem::path& file) {
  ERR_clear_error();
  Bio in = read_file_bio(file, "certificate");
  Certificate cert(PEM_read_bio_X509(in.get(), nullptr, nullptr, nullptr));
  if (!cert) fail("'" + file.string() + "' is not a PEM certificate");
  return cert;
}

PrivateKey read_key(const std::filesystem::path& file) {
  ERR_clear_error();
  Bio in = read_file_bio(file, "private key");
  PrivateKey key(PEM_read_bio_PrivateKey(in.get(), nullptr, nullptr, nullptr));
  if (!key) fail("'" + file.string() + "' is not a PEM private key");
  return key;
}

std::string subject_rfc2253(const Certificate& cert) {
  Bio out = memory_bio();
  if (X509_NAME_print_ex(out.get(), X509_get_subject_name(cert.get()), 0, XN_FLAG_RFC2253 & ~ASN1_STRFLGS_ESC_MSB) <
      0) {
    fail("X509_NAME_print_ex");
  }
  return bio_text(out.get());
}

Validity validity_of(const Certificate& cert) {
  const auto to_time = [](const ASN1_TIME* t) {
    std::tm tm{};
    if (ASN1_TIME_to_tm(t, &tm) != 1) fail("ASN1_TIME_to_tm");
    return timegm(&tm);
  };
  return {to_time(X509_get0_notBefore(cert.get())), to_time(X509_get0_notAfter(cert.get()))};
}

bool key_matches(const Certificate& cert, const PrivateKey& key) {
  const bool ok = X509_check_private_key(cert.get(), key.get()) == 1;
  ERR_clear_error();
  return ok;
}

void verify_certificate(const Certificate& cert, const Certificate& ca, std::time_t at, const std::string& what) {
  ERR_clear_error();
  std::unique_ptr<X509_STORE, decltype(&X509_STORE_free)> store(X509_STORE_new(), &X509_STORE_free);
  std::unique_ptr<X509_STORE_CTX, decltype(&X509_STORE_CTX_free)> ctx(X509_STORE_CTX_new(), &X509_STORE_CTX_free);
  if (!store || !ctx) fail("X509_STORE_new");
  check(X509_STORE_add_cert(store.get(), ca.get()), "X509_STORE_add_cert");
  check(X509_STORE_CTX_init(ctx.get(), store.get(), cert.get(), nullptr), "X509_STORE_CTX_init");
  X509_STORE_CTX_set_time(ctx.get(), 0, at);
  if (X509_verify_cert(ctx.get()) != 1) {
    const int err = X509_STORE_CTX_get_error(ctx.get());
    ERR_clear_error();
    throw std::runtime_error(what + ": " + X509_verify_cert_error_string(err) + " (checked against the CA " +
                             subject_rfc2253(ca) + " at " + iso8601_utc(at) + " UTC)");
  }
}

std::string smime_sign(const std::string& text, const Certificate& signer, const PrivateKey& key) {
  ERR_clear_error();
  const int flags = PKCS7_DETACHED | PKCS7_TEXT | PKCS7_STREAM;
  Bio in(BIO_new_mem_buf(text.data(), static_cast<int>(text.size())));
  if (!in) fail("BIO_new_mem_buf");
  std::unique_ptr<PKCS7, decltype(&PKCS7_free)> p7(PKCS7_sign(signer.get(), key.get(), nullptr, in.get(), flags),
                                                   &PKCS7_free);
  if (!p7) fail("PKCS7_sign");
  Bio out = memory_bio();
  check(SMIME_write_PKCS7(out.get(), p7.get(), in.get(), flags), "SMIME_write_PKCS7");
  return bio_text(out.get());
}

std::string smime_verify(const std::filesystem::path& file, const Certificate& ca) {
  ERR_clear_error();
  Bio in = read_file_bio(file, "signed document");
  BIO* content_raw = nullptr;
  std::unique_ptr<PKCS7, decltype(&PKCS7_free)> p7(SMIME_read_PKCS7(in.get(), &content_raw), &PKCS7_free);
  Bio content(content_raw);
  if (!p7) fail("'" + file.string() + "' is not an S/MIME signed document");
  std::unique_ptr<X509_STORE, decltype(&X509_STORE_free)> store(X509_STORE_new(), &X509_STORE_free);
  if (!store) fail("X509_STORE_new");
  check(X509_STORE_add_cert(store.get(), ca.get()), "X509_STORE_add_cert");
  Bio out = memory_bio();
  if (PKCS7_verify(p7.get(), nullptr, store.get(), content.get(), out.get(), PKCS7_TEXT) != 1) {
    fail("the signature of '" + file.string() +
         "' does not verify against the CA (altered, signed by another CA, or by a role's key)");
  }
  // And the signer is the CA itself, not merely a certificate the CA issued.
  STACK_OF(X509)* signers = PKCS7_get0_signers(p7.get(), nullptr, 0);
  const bool by_ca =
      signers != nullptr && sk_X509_num(signers) == 1 && X509_cmp(sk_X509_value(signers, 0), ca.get()) == 0;
  sk_X509_free(signers);
  if (!by_ca) throw std::runtime_error("'" + file.string() + "' is not signed by the CA itself");
  return bio_text(out.get());
}

std::string iso8601_utc(std::time_t t) {
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  return buf;
}

}  // namespace perch::twin::security::pki
