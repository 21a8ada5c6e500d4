#!/usr/bin/env python3
"""Splits a multipart/mixed answer with Python's email package (an independent parser).

usage: parse_multipart.py CONTENT_TYPE BODY_FILE OUT_DIR
Writes each part's payload to OUT_DIR/<n>.bin and prints, one line per part, its Content-Type,
X-Lightcast-View and Content-Disposition filename separated by tabs.
"""
import email
import email.policy
import sys


def main():
    content_type, body_file, out_dir = sys.argv[1:4]
    with open(body_file, "rb") as f:
        body = f.read()
    message = email.message_from_bytes(
        b"Content-Type: " + content_type.encode() + b"\r\n\r\n" + body,
        policy=email.policy.HTTP)
    if not message.is_multipart() or message.get_content_type() != "multipart/mixed":
        sys.exit("not multipart/mixed")
    if message.defects:
        sys.exit("defects: %r" % message.defects)
    for n, part in enumerate(message.iter_parts()):
        if part.defects:
            sys.exit("part %d defects: %r" % (n, part.defects))
        with open("%s/%d.bin" % (out_dir, n), "wb") as f:
            f.write(part.get_payload(decode=True))
        print("%s\t%s\t%s" % (part.get_content_type(), part["X-Lightcast-View"],
                              part.get_filename()))


if __name__ == "__main__":
    main()
