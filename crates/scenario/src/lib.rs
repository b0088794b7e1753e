//! The Flotilla scenario file: schema, defaults and validation with precise errors.
