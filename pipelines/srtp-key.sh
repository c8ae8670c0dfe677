# Sourced by the sender scripts (send-loopback.sh, send-rpi-camera.sh; copy it
# beside them): the srtpenc element for SRTP_KEY, from the same key files as
# tgboa (`tgboa keygen srtp FILE`: the master key + salt as hex, or raw bytes)
# and under the same rule: a key file its group or others may read, write or
# execute is refused, as tgboa's core::read_key_file refuses it.
#
# srtp_element SCRIPT FILE CIPHER AUTH  sets the array srtp_enc, or prints one
# line naming SCRIPT and exits 2. AUTH empty: hmac-sha1-80 for ICM, null for GCM.
srtp_element() {
  local script="$1" file="$2" cipher="$3" auth="$4" length default_auth mode hex
  case "$cipher" in
    aes-128-icm) length=30 default_auth=hmac-sha1-80 ;;
    aes-256-icm) length=46 default_auth=hmac-sha1-80 ;;
    aes-128-gcm) length=28 default_auth=null ;;
    aes-256-gcm) length=44 default_auth=null ;;
    *) echo "$script: SRTP_CIPHER must be aes-128-icm, aes-256-icm, aes-128-gcm or aes-256-gcm" >&2; exit 2 ;;
  esac
  auth="${auth:-$default_auth}"
  # The pairs srtpdec accepts and tgboa's validate_srtp allows: GCM
  # authenticates itself, an ICM cipher without a tag would accept forgeries.
  case "$cipher/$auth" in
    *-icm/hmac-sha1-80 | *-icm/hmac-sha1-32 | *-gcm/null) ;;
    *) echo "$script: SRTP_AUTH=$auth does not go with SRTP_CIPHER=$cipher (ICM: hmac-sha1-80 or hmac-sha1-32; GCM: null)" >&2
       exit 2 ;;
  esac
  if [[ ! -f "$file" ]]; then
    echo "$script: SRTP_KEY: $file: no such file" >&2
    exit 2
  fi
  mode="$(stat -L -c %a "$file")"
  if (( (8#$mode & 8#077) != 0 )); then
    echo "$script: SRTP_KEY: $file: mode $mode lets others than its owner use the key (chmod 600 it)" >&2
    exit 2
  fi
  hex="$(tr -d ' \t\r\n\000' < "$file")"  # NULs too: bash would warn about them in a raw key
  if [[ ! "$hex" =~ ^[0-9a-fA-F]+$ || ${#hex} -ne $((2 * length)) ]]; then
    if [[ "$(stat -L -c %s "$file")" -ne "$length" ]]; then
      echo "$script: SRTP_KEY: $file: neither $length raw bytes nor $((2 * length)) hex digits (a $cipher key)" >&2
      exit 2
    fi
    hex="$(od -A n -v -t x1 "$file" | tr -d ' \n')"
  fi
  # srtpenc takes the key as hex on the command line (a GstBuffer property);
  # the RTCP suite is set as tgboa's receiver expects it, though no RTCP is sent.
  srtp_enc=(srtpenc "key=$hex" "rtp-cipher=$cipher" "rtp-auth=$auth" "rtcp-cipher=$cipher" "rtcp-auth=$auth")
}
