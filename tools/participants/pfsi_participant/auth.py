"""The run's secret and the handshake's HMACs (docs/protocol.md §12)."""

import hashlib
import hmac
import os
import re
import stat

from .wire import InputError, MAX_SECRET_FILE_BYTES, MIN_SECRET_HEX


def read_secret_file(path):
    """The HMAC key of the run: the hex digits of the secret file at `path`, as ASCII bytes (final newline removed).

    Raises InputError naming --secret-file if the file is missing or unreadable, not a regular file, readable or
    writable by group or others, larger than 4 KiB, or does not hold only lowercase hex digits, at least 32 of them.
    """
    where = f"--secret-file {path}"
    try:
        fd = os.open(path, os.O_RDONLY | os.O_CLOEXEC)
    except OSError as error:
        raise InputError(f"{where}: cannot open the secret file: {error.strerror}") from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            raise InputError(f"{where}: is not a regular file")
        if info.st_mode & 0o066:
            raise InputError(f"{where}: is readable or writable by group or others (mode "
                             f"{stat.S_IMODE(info.st_mode):04o}): the secret must be private to its owner (chmod 600)")
        data = b""
        while len(data) <= MAX_SECRET_FILE_BYTES:
            chunk = os.read(fd, MAX_SECRET_FILE_BYTES + 1 - len(data))
            if not chunk:
                break
            data += chunk
    except OSError as error:
        raise InputError(f"{where}: cannot read: {error.strerror}") from None
    finally:
        os.close(fd)
    if len(data) > MAX_SECRET_FILE_BYTES:
        raise InputError(f"{where}: is larger than 4 KiB: not a pfsi secret file")
    key = data.rstrip(b" \t\r\n")
    if not re.fullmatch(rb"[0-9a-f]*", key):
        raise InputError(f"{where}: must hold lowercase hex digits only (and a final newline)")
    if len(key) < MIN_SECRET_HEX:
        raise InputError(f"{where}: holds {len(key)} hex digits, at least {MIN_SECRET_HEX} (128 bits) are needed; make "
                         "one with: umask 077; head -c 32 /dev/urandom | od -An -tx1 | tr -d ' \\n' > secret")
    return key


def add_secret_argument(parser):
    """The --secret-file option of every participant (argparse); `secret_of(args)` reads it."""
    parser.add_argument("--secret-file", metavar="PATH",
                        help="the run's secret (docs/protocol.md \"Authentication\"); needed to serve tcp://")


def secret_of(args):
    """The key of args.secret_file (InputError if the file is bad), or None when the option was not given."""
    return read_secret_file(args.secret_file) if args.secret_file else None


def hello_auth(key, role, nonce):
    """hex HMAC-SHA256(key, "pfsi/1 HELLO <role> <nonce>"): the coupler's proof in its HELLO."""
    return hmac.new(key, f"pfsi/1 HELLO {role} {nonce}".encode(), hashlib.sha256).hexdigest()


def welcome_auth(key, role, nonce):
    """hex HMAC-SHA256(key, "pfsi/1 WELCOME <role> <nonce>"): the participant's proof in its WELCOME."""
    return hmac.new(key, f"pfsi/1 WELCOME {role} {nonce}".encode(), hashlib.sha256).hexdigest()


def is_hex(value, digits):
    return isinstance(value, str) and len(value) == digits and re.fullmatch("[0-9a-f]*", value) is not None


def servable_without_secret(endpoint):
    """Only ipc:// (a socket file) and inproc:// may be served without a secret."""
    return endpoint.startswith(("ipc://", "inproc://"))
