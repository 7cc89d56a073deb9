//! Where a store lives: its catalogue database (an embedded SQLite file, the default, or a
//! shared PostgreSQL server) and the folder its MCAP files go to; and [`Sql`], the query
//! builder whose numbered placeholders (`$1`, `$2`, …) both backends read.

use crate::{StoreError, CATALOGUE_FILE, MCAP_DIR};
use sqlx::any::{Any, AnyArguments, AnyQueryResult, AnyRow};
use sqlx::AnyPool;
use sqlx::{Arguments, Encode, FromRow, Type};
use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

/// Which database engine holds a catalogue (for the few statements that differ).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Backend {
    /// An embedded SQLite file.
    Sqlite,
    /// A PostgreSQL server.
    Postgres,
}

/// The catalogue database: a SQLite file or a PostgreSQL URL. `Display` and `Debug` print a
/// PostgreSQL URL with its password replaced by `***`, so that errors and logs can name it.
#[derive(Clone, PartialEq, Eq)]
pub enum Catalogue {
    /// A SQLite file (created when missing).
    Sqlite(PathBuf),
    /// A `postgres://` or `postgresql://` URL (the database is created when missing).
    Postgres(String),
}

impl Catalogue {
    /// Parses `postgres://…`, `postgresql://…`, `sqlite:PATH` (also `sqlite://PATH`) or a bare
    /// file path.
    pub fn parse(text: &str) -> Result<Catalogue, StoreError> {
        let bad = |reason: &'static str| StoreError::BadCatalogue {
            value: redact(text),
            reason,
        };
        if text.starts_with("postgres://") || text.starts_with("postgresql://") {
            sqlx::postgres::PgConnectOptions::from_str(text)
                .map_err(|_| bad("not a valid postgres:// URL"))?;
            return Ok(Catalogue::Postgres(text.to_string()));
        }
        if let Some(path) = text
            .strip_prefix("sqlite://")
            .or_else(|| text.strip_prefix("sqlite:"))
        {
            if path.is_empty() || path.contains('?') {
                return Err(bad("expected sqlite:PATH with a file path and no options"));
            }
            return Ok(Catalogue::Sqlite(PathBuf::from(path)));
        }
        if text.is_empty() {
            return Err(bad("expected postgres://…, sqlite:PATH or a file path"));
        }
        if text.contains("://") {
            return Err(bad(
                "unknown kind of catalogue: expected postgres://…, sqlite:PATH or a file path",
            ));
        }
        Ok(Catalogue::Sqlite(PathBuf::from(text)))
    }

    /// The text it was parsed from, password included: for handing it to a child process
    /// (through its environment, not its command line); print it with `Display` instead.
    pub fn url(&self) -> String {
        match self {
            Catalogue::Sqlite(path) => format!("sqlite:{}", path.display()),
            Catalogue::Postgres(url) => url.clone(),
        }
    }

    /// The engine.
    pub fn backend(&self) -> Backend {
        match self {
            Catalogue::Sqlite(_) => Backend::Sqlite,
            Catalogue::Postgres(_) => Backend::Postgres,
        }
    }
}

impl FromStr for Catalogue {
    type Err = StoreError;

    fn from_str(text: &str) -> Result<Catalogue, StoreError> {
        Catalogue::parse(text)
    }
}

impl fmt::Display for Catalogue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Catalogue::Sqlite(path) => write!(f, "{}", path.display()),
            Catalogue::Postgres(url) => f.write_str(&redact(url)),
        }
    }
}

impl fmt::Debug for Catalogue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Catalogue::Sqlite(path) => f.debug_tuple("Sqlite").field(path).finish(),
            Catalogue::Postgres(url) => f.debug_tuple("Postgres").field(&redact(url)).finish(),
        }
    }
}

/// A URL with the password of its user info (`user:password@`) replaced by `***`.
pub fn redact(url: &str) -> String {
    let Some(scheme_end) = url.find("://") else {
        return url.to_string();
    };
    let rest = &url[scheme_end + 3..];
    let authority_end = rest.find(['/', '?', '#']).unwrap_or(rest.len());
    let authority = &rest[..authority_end];
    let Some(at) = authority.rfind('@') else {
        return url.to_string();
    };
    let user_info = &authority[..at];
    let Some(colon) = user_info.find(':') else {
        return url.to_string();
    };
    format!(
        "{}{}:***{}",
        &url[..scheme_end + 3],
        &user_info[..colon],
        &rest[at..]
    )
}

/// Where a store keeps its catalogue and MCAP files, and the data directory it belongs to.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StoreLocation {
    /// The data directory (locks and other local files live there).
    pub data_dir: PathBuf,
    /// The catalogue database.
    pub catalogue: Catalogue,
    /// The folder of MCAP files: every machine that shares a PostgreSQL catalogue mounts it.
    pub mcap_dir: PathBuf,
}

impl StoreLocation {
    /// The embedded default: `data_dir/touchline.sqlite` and `data_dir/mcap`.
    pub fn in_data_dir(data_dir: impl AsRef<Path>) -> StoreLocation {
        StoreLocation::new(data_dir, None, None)
    }

    /// The data directory with a catalogue and an MCAP folder where given (the embedded
    /// defaults where not).
    pub fn new(
        data_dir: impl AsRef<Path>,
        catalogue: Option<Catalogue>,
        mcap_dir: Option<PathBuf>,
    ) -> StoreLocation {
        let data_dir = data_dir.as_ref().to_path_buf();
        StoreLocation {
            catalogue: catalogue
                .unwrap_or_else(|| Catalogue::Sqlite(data_dir.join(CATALOGUE_FILE))),
            mcap_dir: mcap_dir.unwrap_or_else(|| data_dir.join(MCAP_DIR)),
            data_dir,
        }
    }
}

/// A query assembled piece by piece whose values are bound, not spliced: [`Sql::push_bind`]
/// writes the next numbered placeholder (`$1`, `$2`, …), which PostgreSQL and sqlx's SQLite
/// driver both read (sqlx's `QueryBuilder<Any>` writes `?`, which PostgreSQL refuses).
pub struct Sql {
    text: String,
    args: AnyArguments<'static>,
    error: Option<sqlx::error::BoxDynError>,
}

impl Sql {
    /// A query starting with `text`.
    pub fn new(text: impl Into<String>) -> Sql {
        Sql {
            text: text.into(),
            args: AnyArguments::default(),
            error: None,
        }
    }

    /// Appends SQL text.
    pub fn push(&mut self, text: impl AsRef<str>) -> &mut Sql {
        self.text.push_str(text.as_ref());
        self
    }

    /// Appends the next placeholder and binds `value` to it.
    pub fn push_bind<T>(&mut self, value: T) -> &mut Sql
    where
        T: 'static + Encode<'static, Any> + Type<Any>,
    {
        if let Err(e) = self.args.add(value) {
            self.error.get_or_insert(e);
        }
        let n = self.args.len();
        self.text.push('$');
        self.text.push_str(&n.to_string());
        self
    }

    /// The SQL text so far.
    pub fn sql(&self) -> &str {
        &self.text
    }

    fn take(self) -> Result<(String, AnyArguments<'static>), sqlx::Error> {
        match self.error {
            Some(e) => Err(sqlx::Error::Encode(e)),
            None => Ok((self.text, self.args)),
        }
    }

    /// Runs it, returning every row as `R`.
    pub async fn fetch_all<R>(self, pool: &AnyPool) -> Result<Vec<R>, sqlx::Error>
    where
        R: for<'r> FromRow<'r, AnyRow> + Send + Unpin,
    {
        let (text, args) = self.take()?;
        sqlx::query_as_with(&text, args).fetch_all(pool).await
    }

    /// Runs a statement.
    pub async fn execute(self, pool: &AnyPool) -> Result<AnyQueryResult, sqlx::Error> {
        let (text, args) = self.take()?;
        sqlx::query_with(&text, args).execute(pool).await
    }
}

/// For the tests of this and other crates: which catalogue a test's store uses. Without
/// [`POSTGRES_ENV`] every test uses the embedded SQLite default; with it (a server URL, e.g.
/// `postgres://touchline:touchline@127.0.0.1:5432/postgres`) each data directory gets its own
/// database on that server, named after the directory, so tests run in parallel and a test
/// that reopens a store, or starts a daemon process on it, finds the same database.
pub mod testing {
    use super::{Catalogue, StoreLocation};
    use sha2::Digest as _;
    use std::path::Path;

    /// The variable naming the PostgreSQL server the tests use.
    pub const POSTGRES_ENV: &str = "TOUCHLINE_TEST_POSTGRES";
    /// The prefix of every test database's name (`scripts/test` drops them afterwards).
    pub const DATABASE_PREFIX: &str = "touchline_test_";

    /// The catalogue of the store in `data_dir`: `None` (the SQLite default) unless
    /// [`POSTGRES_ENV`] names a server.
    pub fn catalogue(data_dir: &Path) -> Option<Catalogue> {
        let server = std::env::var(POSTGRES_ENV).ok().filter(|s| !s.is_empty())?;
        let absolute = std::path::absolute(data_dir).unwrap_or_else(|_| data_dir.to_path_buf());
        let digest = sha2::Sha256::digest(absolute.as_os_str().as_encoded_bytes());
        let name: String = digest[..12].iter().map(|b| format!("{b:02x}")).collect();
        // Replace the server URL's database (the path after the authority) with this one.
        let (base, query) = match server.split_once('?') {
            Some((base, query)) => (base, Some(query)),
            None => (server.as_str(), None),
        };
        let authority_start = base.find("://").map_or(0, |i| i + 3);
        let base = match base[authority_start..].find('/') {
            Some(slash) => &base[..authority_start + slash],
            None => base,
        };
        let mut url = format!("{base}/{DATABASE_PREFIX}{name}");
        if let Some(query) = query {
            url.push('?');
            url.push_str(query);
        }
        Some(Catalogue::Postgres(url))
    }

    /// Whether the tests run on PostgreSQL.
    pub fn on_postgres() -> bool {
        std::env::var(POSTGRES_ENV).is_ok_and(|s| !s.is_empty())
    }

    /// The location of the store in `data_dir` (its MCAP folder is `data_dir/mcap` either way).
    pub fn location(data_dir: &Path) -> StoreLocation {
        StoreLocation::new(data_dir, catalogue(data_dir), None)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn catalogues_parse_and_name_themselves_without_passwords() {
        assert_eq!(
            Catalogue::parse("sqlite:/a/b.sqlite").unwrap(),
            Catalogue::Sqlite(PathBuf::from("/a/b.sqlite"))
        );
        assert_eq!(
            Catalogue::parse("sqlite:///a/b.sqlite").unwrap(),
            Catalogue::Sqlite(PathBuf::from("/a/b.sqlite"))
        );
        assert_eq!(
            Catalogue::parse("rel/c.sqlite").unwrap(),
            Catalogue::Sqlite(PathBuf::from("rel/c.sqlite"))
        );
        let pg = Catalogue::parse("postgres://me:secret@db.lab:5432/touchline").unwrap();
        assert_eq!(pg.backend(), Backend::Postgres);
        assert_eq!(pg.to_string(), "postgres://me:***@db.lab:5432/touchline");
        assert!(!format!("{pg:?}").contains("secret"));
        assert_eq!(
            redact("postgresql://me@db/t?sslmode=require"),
            "postgresql://me@db/t?sslmode=require"
        );
        let err = Catalogue::parse("mysql://me:pw@db/t")
            .unwrap_err()
            .to_string();
        assert!(err.contains("mysql://me:***@db/t"), "{err}");
        assert!(err.contains("postgres://"), "{err}");
        assert!(Catalogue::parse("").is_err());
    }

    #[test]
    fn test_catalogues_are_one_database_per_data_dir() {
        // Only the URL arithmetic: the variable itself is left to the environment.
        if testing::on_postgres() {
            let a = testing::catalogue(Path::new("/tmp/a")).unwrap().to_string();
            let b = testing::catalogue(Path::new("/tmp/b")).unwrap().to_string();
            assert_ne!(a, b);
            assert_eq!(
                Some(a),
                testing::catalogue(Path::new("/tmp/a")).map(|c| c.to_string())
            );
        } else {
            assert!(testing::catalogue(Path::new("/tmp/a")).is_none());
        }
    }
}
